// The plots against time, drawn by uPlot: the cylinders' set-point runs (the paper's Fig. 2),
// their velocities, the pump flow against its limit and the cutting angle; with a simulation,
// the actual cylinder lengths over the set points. A vertical line follows the animation.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

export const DRIVES = ['boom', 'arm', 'bucket'] as const;
export const DRIVE_COLORS = { boom: '#1f77b4', arm: '#d62728', bucket: '#2ca02c' };

const CHART_HEIGHT = 220;

export interface Line {
  label: string;
  values: number[];
  color: string;
  dash?: number[];
}

export class Charts {
  private plots: uPlot[] = [];

  constructor(private readonly root: HTMLElement) {
    // The charts follow the page's width: two side by side, or one when the page is narrow.
    new ResizeObserver(() => {
      const width = this.width();
      for (const plot of this.plots) if (plot.width !== width) plot.setSize({ width, height: CHART_HEIGHT });
    }).observe(root);
  }

  /** Each chart's width: half the row less the gap, or the whole row below 720 px. */
  private width(): number {
    const row = this.root.clientWidth - 32;
    return Math.floor(Math.max(240, row >= 720 ? (row - 16) / 2 : row));
  }

  clear(): void {
    for (const plot of this.plots) plot.destroy();
    this.plots = [];
    this.root.replaceChildren();
  }

  add(title: string, unit: string, t: number[], lines: Line[], id: string): void {
    const figure = document.createElement('figure');
    figure.className = 'chart';
    figure.dataset.chart = id;
    this.root.append(figure);
    const options: uPlot.Options = {
      title: `${title} [${unit}]`,
      width: this.width(),
      height: CHART_HEIGHT,
      scales: { x: { time: false } },
      // Ticks with their significant digits: a pump flow in m³/s is a few 1e-4.
      axes: [{ label: 't [s]' }, { label: unit, size: 64, values: (_, ticks) => ticks.map((v) => String(Number(v.toPrecision(3)))) }],
      series: [{ label: 't' }, ...lines.map((line) => ({
        label: line.label, stroke: line.color, width: 1.5, dash: line.dash,
      }))],
      cursor: { sync: { key: 'exmo-time' } },
    };
    this.plots.push(new uPlot(options, [t, ...lines.map((line) => line.values)], figure));
  }

  /** Moves every plot's cursor to time `t`. */
  mark(t: number): void {
    for (const plot of this.plots) {
      const left = plot.valToPos(t, 'x');
      if (Number.isFinite(left)) plot.setCursor({ left, top: plot.bbox.height / devicePixelRatio / 2 });
    }
  }
}
