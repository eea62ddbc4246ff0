// exmo's plan report: draws the page from the JSON data blob that exmo embeds in report.html
// (src/report.cpp writes it). Plain JavaScript and the uPlot library, both inline in the page,
// so the report opens from a file with no network.
(function () {
  'use strict';

  const DRIVES = ['boom', 'arm', 'bucket'];
  const DRIVE_COLORS = { boom: '#1f77b4', arm: '#d62728', bucket: '#2ca02c' };
  const CHART_HEIGHT = 240;
  const FIG6_HEIGHT = 340;
  const SYNC_KEY = 'exmo-time';

  const root = document.getElementById('report');
  const data = JSON.parse(document.getElementById('exmo-report-data').textContent);
  const summary = data.summary;
  const series = data.series;
  // A machine driven in joint angles (an imported URDF) has joints where others have cylinders,
  // and no pump flow.
  const JOINTS = data.machine.coordinates === 'joints';
  const UNIT = JOINTS ? 'rad' : 'm';
  const charts = []; // {plot, figure, height(width)}
  const MARKS = data.marks;
  const NODE_COLOR = '#d81b60';
  const ARROW_COLOR = '#00897b';
  // The stretches' bands: the planner's supplement in orange, eq. (7)'s changed cutting angle in
  // green.
  const bandColor = (what) => (what.startsWith('eq. (7)') ? 'rgba(46, 160, 67, 0.16)' : 'rgba(255, 152, 0, 0.18)');
  // What the marks' hooks drew, for the browser test: per time chart its bands, and the x–y
  // view's nodes, arrows, planned line, design and existing ground, and fences.
  const drawn = { bands: {}, nodes: 0, arrows: 0, plannedLine: 0, design: 0, existing: 0, cuttingAxis: null, fences: [] };
  // The program's fences (docs/fences.md), each with its closest approach when the plan has one.
  const FENCES = data.fences || [];
  const FENCE_COLOR = '#c62828';

  function element(tag, attributes, children) {
    const node = document.createElement(tag);
    for (const [key, value] of Object.entries(attributes || {})) node.setAttribute(key, value);
    for (const child of [].concat(children || [])) {
      node.append(child instanceof Node ? child : document.createTextNode(String(child)));
    }
    return node;
  }

  function fixed(value, digits) {
    return Number.isFinite(value) ? value.toFixed(digits) : '–';
  }

  function perDrive(values, digits, limits) {
    return DRIVES.map((drive) => {
      const limit = limits && limits[drive] > 0 ? ' / ' + fixed(limits[drive], digits) : '';
      return drive + ' ' + fixed(values[drive], digits) + limit;
    }).join(', ');
  }

  // The shares of the machine's limits that the plan was timed to, as percentages.
  function utilization(limits, planning) {
    const share = (used, of) => (of > 0 ? fixed((100 * used) / of, 0) + '%' : 'n/a');
    const parts = [];
    if (!JOINTS) parts.push('pump ' + share(planning.pump_flow, limits.pump_flow));
    parts.push('speed ' + share(planning.max_speed.boom, limits.max_speed.boom));
    parts.push('acceleration ' + share(planning.max_acceleration.boom, limits.max_acceleration.boom));
    return parts.join(', ');
  }

  // The tip's deviations that mean something for the path: no chord on a closed path, neither
  // without nodes (a cycle).
  function toolPath(measures) {
    const parts = [];
    if ('deviation_from_chord_max' in measures) {
      parts.push(fixed(measures.deviation_from_chord_max * 1e3, 1) + ' mm from the start–end line at most');
    }
    if ('deviation_from_nodes_max' in measures) {
      parts.push(fixed(measures.deviation_from_nodes_max * 1e3, 1) + ' mm from the polyline through the nodes');
    }
    return parts.length ? parts.join(', ') : 'no nodes to measure it from';
  }

  // A simulation's outcome, said first in the header so that a stop cannot be missed; null for a
  // plan alone.
  function closedLoopResult() {
    const m = data.simulation && data.simulation.metrics;
    if (!m) return null;
    if (m.stopped) {
      const stop = m.events.find((e) => e.kind === 'stop' || e.kind === 'estop');
      const cause = stop ? stop.detail.split(':')[0] : 'a stop';
      return { complete: false, text: 'STOPPED at ' + fixed(m.stop_time, 3) + ' s of the ' + fixed(summary.duration, 2) +
        ' s planned, by ' + cause + ': the run did not complete (exmo simulate exits 3). The charts are greyed after it.' };
    }
    if (m.missed_end) {
      return { complete: false, text: 'NOT REACHED: the ' + m.missed_end.drive + ' cylinder ended ' +
        fixed(m.missed_end.distance * 1e3, 1) + ' mm from its last set point (exmo simulate exits 3)' };
    }
    return { complete: true, text: 'Closed loop: ran through to the end, no stop' };
  }

  // ---- The header: the summary of the plan ----
  function header() {
    const limits = summary.limits;
    const pumpLimit = limits.pump_flow > 0 ? ' of ' + fixed(limits.pump_flow * 60e3, 1) : ' (no limit)';
    const rows = [
      ['Method', summary.method],
      ['Machine', summary.machine + (data.machine.source ? ' (' + data.machine.source + ')' : '')],
      ['Timing', summary.timing],
      ['Path', summary.path],
      ['Duration', fixed(summary.duration, 3) + ' s, ' + summary.samples + ' set points every ' +
        fixed(summary.sample_time * 1e3, 0) + ' ms'],
      ['Peak speeds', perDrive(summary.peak_speeds, 3, limits.max_speed) + ' ' + UNIT + '/s'],
      ['Peak accel.', perDrive(summary.peak_accelerations, 2, limits.max_acceleration) + ' ' + UNIT + '/s²'],
      ['Peak pump flow', JOINTS ? 'none: driven in joint angles, no cylinders'
        : fixed(summary.peak_pump_flow * 60e3, 1) + pumpLimit + ' l/min'],
      ['Planned to', utilization(limits, summary.planning_limits) +
        ' of the limits above (the rest is the controllers\' reserve)'],
      ['Tool path', toolPath(summary.tool_path)],
      ['Warnings', summary.warnings.length ? summary.warnings.length : 'none'],
    ];
    const list = element('dl', { class: 'summary' },
      rows.map(([term, value]) => element('div', {}, [element('dt', {}, term), element('dd', {}, value)])));
    const run = closedLoopResult();
    if (run) root.append(element('p', { class: run.complete ? 'run complete' : 'run incomplete', role: 'status' }, run.text));
    root.append(list);
    if (summary.warnings.length) {
      root.append(element('ul', { class: 'warnings' }, summary.warnings.map((w) => element('li', {}, w))));
    }
    if (summary.notes.length) {
      root.append(element('ul', { class: 'notes' }, summary.notes.map((n) => element('li', {}, 'Note: ' + n))));
    }
  }

  // ---- Charts ----
  function section(title, wide) {
    root.append(element('h2', {}, title));
    const grid = element('div', { class: wide ? 'charts wide' : 'charts' });
    root.append(grid);
    return grid;
  }

  function addChart(grid, caption, makeOptions, plotData, height) {
    const figure = element('figure', { class: 'exmo-chart', 'data-chart': String(charts.length) });
    grid.append(figure);
    const width = Math.max(320, figure.clientWidth);
    const heightOf = height || (() => CHART_HEIGHT);
    const options = makeOptions(width, heightOf(width));
    const plot = new uPlot(options, plotData, figure);
    if (caption) figure.append(element('figcaption', {}, caption));
    charts.push({ plot, figure, heightOf });
    return plot;
  }

  // Shades the stretches of the table that are not the motion as programmed, behind the lines.
  function drawBands(u) {
    const context = u.ctx;
    const top = u.bbox.top;
    const bands = [];
    context.save();
    context.font = Math.round(11 * devicePixelRatio) + 'px system-ui, sans-serif';
    context.textBaseline = 'top';
    for (const stretch of MARKS.stretches) {
      const x0 = u.valToPos(stretch.start, 'x', true);
      const x1 = u.valToPos(stretch.end, 'x', true);
      context.fillStyle = bandColor(stretch.what);
      context.fillRect(x0, top, Math.max(1, x1 - x0), u.bbox.height);
      context.fillStyle = '#5b6670';
      context.fillText(stretch.what.startsWith('eq. (7)') ? 'eq. (7)' : 'supplement', x0 + 3, top + 3);
      bands.push({ what: stretch.what, x0, x1 });
    }
    context.restore();
    drawn.bands[u.root.closest('figure').dataset.chart] = bands;
  }

  function timeOptions(title, yLabel, lines, digits, range) {
    return (width, height) => ({
      title,
      width,
      height,
      hooks: MARKS.stretches.length ? { drawClear: [drawBands] } : {},
      cursor: { sync: { key: SYNC_KEY } },
      scales: range ? { x: { time: false }, y: { range: () => range } } : { x: { time: false } },
      axes: [
        { label: 't, s' },
        { label: yLabel, size: 64, values: (u, ticks) => ticks.map((v) => v.toFixed(digits)) },
      ],
      series: [{ label: 't, s', value: (u, v) => (v == null ? '–' : v.toFixed(3)) }].concat(
        lines.map((line) => Object.assign({
          width: 2,
          points: { show: false },
          value: (u, v) => (v == null ? '–' : v.toFixed(digits + 1)),
        }, line))),
    });
  }

  function cylinderCharts() {
    if (JOINTS) {
      const grid = section('Set points: joint angles (the machine is driven in joint angles)');
      for (const drive of DRIVES) {
        const range = 'limits ' + fixed(data.machine.min_lengths[drive], 3) + '–' +
          fixed(data.machine.max_lengths[drive], 3) + ' rad';
        addChart(grid, drive + ' joint; ' + range,
          timeOptions(drive + ' joint angle', 'θ, rad', [{ label: drive, stroke: DRIVE_COLORS[drive] }], 3),
          [series.t, series.cylinders[drive]]);
      }
      return;
    }
    const grid = section('Set points: cylinder lengths (the paper’s Fig. 2)');
    for (const drive of DRIVES) {
      const stroke = 'stroke ' + fixed(data.machine.min_lengths[drive], 3) + '–' +
        fixed(data.machine.max_lengths[drive], 3) + ' m';
      addChart(grid, drive + ' cylinder, pin to pin; ' + stroke,
        timeOptions(drive + ' cylinder length', 'L, m',
          [{ label: drive, stroke: DRIVE_COLORS[drive] }], 3),
        [series.t, series.cylinders[drive]]);
    }
  }

  function motionCharts() {
    const grid = section(JOINTS ? 'Velocities and cutting angle' : 'Velocities, pump flow and cutting angle');
    const maxSpeed = data.limits.max_speed;
    addChart(grid, 'limits: ' + perDrive(maxSpeed, 3) + ' ' + UNIT + '/s',
      timeOptions(JOINTS ? 'Joint velocities' : 'Cylinder velocities', JOINTS ? 'ω, rad/s' : 'v, m/s',
        DRIVES.map((drive) => ({ label: drive, stroke: DRIVE_COLORS[drive] })), 3),
      [series.t].concat(DRIVES.map((drive) => series.cylinder_rates[drive])));

    if (!JOINTS) pumpChart(grid);
    const range = cutRange();
    drawn.cuttingAxis = range;
    addChart(grid, 'from the tool velocity’s direction to the teeth direction; held at rest' +
      (range ? '. The axis is fitted to the cut (the tip below the ground, dragged towards the machine, outside a marked supplement): ' +
        fixed(range[0], 0) + ' to ' + fixed(range[1], 0) + ' deg; the runs above the ground may leave it' : ''),
    timeOptions('Cutting angle', 'δ, deg', [{ label: 'cutting angle', stroke: '#8c564b' }], 1, range),
    [series.t, series.cutting_angle_deg]);
  }

  // The cutting angle's range where the tool cuts (series.cutting: the tip below the ground,
  // dragged towards the machine), outside a supplement. Null when it never cuts (the axis then
  // fits everything).
  function cutRange() {
    const supplements = MARKS.stretches.filter((s) => !s.what.startsWith('eq. (7)'));
    let low = Infinity, high = -Infinity;
    series.t.forEach((t, k) => {
      if (!series.cutting[k]) return;
      if (supplements.some((s) => t > s.start && t <= s.end)) return;
      low = Math.min(low, series.cutting_angle_deg[k]);
      high = Math.max(high, series.cutting_angle_deg[k]);
    });
    if (!(low <= high)) return null;
    const margin = Math.max(2, 0.1 * (high - low));
    return [low - margin, high + margin];
  }

  function pumpChart(grid) {
    const pumpLimit = data.limits.pump_flow_l_min;
    const pumpLines = [{ label: 'pump flow', stroke: '#6a3d9a', fill: 'rgba(106, 61, 154, 0.08)' }];
    const pumpData = [series.t, series.pump_flow_l_min];
    if (pumpLimit > 0) {
      pumpLines.push({ label: 'limit', stroke: '#b00020', dash: [8, 5], width: 1.5 });
      pumpData.push(series.t.map(() => pumpLimit));
    }
    addChart(grid, pumpLimit > 0 ? 'Σ area·|v|; the dashed line is the pump’s output, ' + fixed(pumpLimit, 1) + ' l/min'
      : 'Σ area·|v|; this plan has no pump limit',
    timeOptions('Pump flow', 'Q, l/min', pumpLines, 1), pumpData);
  }

  // ---- The x–y view: tool path over the fixture, equal scales on both axes ----
  function extentOf(polylines) {
    const e = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
    for (const [xs, ys] of polylines) {
      for (let i = 0; i < xs.length; i++) {
        e.x0 = Math.min(e.x0, xs[i]); e.x1 = Math.max(e.x1, xs[i]);
        e.y0 = Math.min(e.y0, ys[i]); e.y1 = Math.max(e.y1, ys[i]);
      }
    }
    return e;
  }

  // A tile of diagonal strokes, repeated over what lies beyond a fence.
  function hatchPattern(context, scale) {
    const tile = document.createElement('canvas');
    const size = Math.round(8 * scale);
    tile.width = tile.height = size;
    const c = tile.getContext('2d');
    c.strokeStyle = FENCE_COLOR;
    c.lineWidth = Math.max(1, scale);
    c.beginPath();
    // The diagonal and its two corner ends, so that the strokes run on across tiles.
    for (const shift of [-size, 0, size]) {
      c.moveTo(shift, size);
      c.lineTo(shift + size, 0);
    }
    c.stroke();
    return context.createPattern(tile, 'repeat');
  }

  // The fences, behind the lines: a ceiling, floor or wall as its line and a hatched band beyond
  // it, a zone as a hatched polygon.
  function drawFenceAreas(u) {
    if (!FENCES.length) return;
    const context = u.ctx;
    const scale = devicePixelRatio;
    const b = u.bbox;
    const band = 14 * scale;
    const px = (x) => u.valToPos(x, 'x', true);
    const py = (y) => u.valToPos(y, 'y', true);
    context.save();
    context.beginPath();
    context.rect(b.left, b.top, b.width, b.height);
    context.clip();
    context.fillStyle = hatchPattern(context, scale);
    context.strokeStyle = FENCE_COLOR;
    context.lineWidth = 2 * scale;
    drawn.fences = [];
    for (const fence of FENCES) {
      context.beginPath();
      if (fence.type === 'zone') {
        const [xs, ys] = fence.polygon;
        xs.forEach((x, k) => (k ? context.lineTo(px(x), py(ys[k])) : context.moveTo(px(x), py(ys[k]))));
        context.closePath();
        context.fill();
        context.stroke();
      } else {
        const vertical = fence.type === 'front_wall' || fence.type === 'cab_wall';
        const at = vertical ? px(fence.level) : py(fence.level);
        // Beyond: above a ceiling (up the screen), below a floor, past a front wall, behind a cab wall.
        const beyond = fence.type === 'ceiling' || fence.type === 'cab_wall' ? -band : band;
        if (vertical) {
          context.fillRect(Math.min(at, at + beyond), b.top, band, b.height);
          context.moveTo(at, b.top);
          context.lineTo(at, b.top + b.height);
        } else {
          context.fillRect(b.left, Math.min(at, at + beyond), b.width, band);
          context.moveTo(b.left, at);
          context.lineTo(b.left + b.width, at);
        }
        context.stroke();
      }
      // A point in the hatching, in canvas pixels, where the browser test looks for it.
      const inside = fence.type === 'zone'
        ? { x: px(fence.polygon[0].reduce((sum, x) => sum + x, 0) / fence.polygon[0].length),
          y: py(fence.polygon[1].reduce((sum, y) => sum + y, 0) / fence.polygon[1].length) }
        : fence.type === 'ceiling' || fence.type === 'floor'
          ? { x: b.left + b.width / 2, y: py(fence.level) + (fence.type === 'ceiling' ? -band : band) / 2 }
          : { x: px(fence.level) + (fence.type === 'cab_wall' ? -band : band) / 2, y: b.top + b.height / 2 };
      drawn.fences.push({ label: fence.label, type: fence.type, inside, approach: null });
    }
    context.restore();
  }

  // Over the lines: each fence's name beside it, and its closest approach as a ring on the guarded
  // part's nearest point, a dashed line to a half-plane fence and the clearance.
  function drawFenceMarks(u) {
    if (!FENCES.length) return;
    const context = u.ctx;
    const scale = devicePixelRatio;
    const b = u.bbox;
    const px = (x) => u.valToPos(x, 'x', true);
    const py = (y) => u.valToPos(y, 'y', true);
    context.save();
    context.font = Math.round(11 * scale) + 'px system-ui, sans-serif';
    context.fillStyle = context.strokeStyle = FENCE_COLOR;
    context.lineWidth = 1.5 * scale;
    const pad = 4 * scale;
    // Text on a white halo, readable over the lines it crosses.
    const label = (text, x, y) => {
      context.save();
      context.strokeStyle = '#fff';
      context.lineWidth = 3 * scale;
      context.strokeText(text, x, y);
      context.restore();
      context.fillText(text, x, y);
    };
    FENCES.forEach((fence, i) => {
      const name = 'fences[' + i + ']';
      context.textBaseline = 'bottom';
      context.textAlign = 'left';
      if (fence.type === 'zone') {
        const [xs, ys] = fence.polygon;
        label(name, px(Math.min(...xs)), py(Math.max(...ys)) - pad);
      } else if (fence.type === 'ceiling' || fence.type === 'floor') {
        context.textBaseline = fence.type === 'ceiling' ? 'top' : 'bottom';
        label(name, b.left + pad, py(fence.level) + (fence.type === 'ceiling' ? pad : -pad));
      } else {
        context.textBaseline = 'top';
        context.textAlign = fence.type === 'front_wall' ? 'right' : 'left';
        label(name, px(fence.level) + (fence.type === 'front_wall' ? -pad : pad), b.top + pad);
      }
      const a = fence.approach;
      if (!a) return;
      const x = px(a.point[0]), y = py(a.point[1]);
      if (fence.type !== 'zone') {
        const vertical = fence.type === 'front_wall' || fence.type === 'cab_wall';
        context.setLineDash([4 * scale, 3 * scale]);
        context.beginPath();
        context.moveTo(x, y);
        context.lineTo(vertical ? px(fence.level) : x, vertical ? y : py(fence.level));
        context.stroke();
        context.setLineDash([]);
      }
      context.beginPath();
      context.arc(x, y, 5 * scale, 0, 2 * Math.PI);
      context.stroke();
      const text = name + ': ' + a.part + ' ' + fixed(a.clearance, 3) + ' m at ' + fixed(a.t, 2) + ' s';
      context.textAlign = 'left';
      context.textBaseline = 'middle';
      label(text, x + 8 * scale, y);
      drawn.fences[i].approach = { x, y, text };
    });
    context.restore();
  }

  function xyView() {
    const grid = section('Tool path in the x–y plane', true);
    const fixture = data.fixture;
    const machine = data.machine;
    const polylines = [data.tool_path];
    polylines.push(machine.base);
    for (const instant of fixture) polylines.push(...Object.values(instant.outlines));
    // The view takes in every fence: a zone's polygon, a half-plane's line.
    for (const fence of FENCES) if (fence.type === 'zone') polylines.push(fence.polygon);
    const e = extentOf(polylines);
    e.y0 = Math.min(e.y0, machine.ground_y);
    e.y1 = Math.max(e.y1, machine.ground_y);
    for (const fence of FENCES) {
      if (fence.type === 'zone') continue;
      const [low, high] = fence.type === 'ceiling' || fence.type === 'floor' ? ['y0', 'y1'] : ['x0', 'x1'];
      e[low] = Math.min(e[low], fence.level);
      e[high] = Math.max(e[high], fence.level);
    }
    const margin = 0.06 * Math.max(e.x1 - e.x0, e.y1 - e.y0, 0.1);
    e.x0 -= margin; e.x1 += margin; e.y0 -= margin; e.y1 += margin;

    const lines = [];
    const plotData = [null];
    function add(line, polyline) {
      lines.push(Object.assign({ width: 1.5, points: { show: false } }, line));
      plotData.push(polyline);
    }
    add({ label: 'ground', stroke: '#8b5a2b', width: 2 }, [[e.x0, e.x1], [machine.ground_y, machine.ground_y]]);
    add({ label: 'base', stroke: '#444', width: 2 }, machine.base);
    // A grade's design profile and the existing ground it is cut from, run by run (gaps between).
    const design = MARKS.design || [], existing = MARKS.existing || [];
    existing.forEach((run) => add({ label: 'existing ground', stroke: '#b08040', width: 1.5, dash: [3, 3] }, run));
    design.forEach((run) => add({ label: 'design', stroke: '#1a9850', width: 2 }, run));
    drawn.design = design.reduce((points, run) => points + run[0].length, 0);
    drawn.existing = existing.reduce((points, run) => points + run[0].length, 0);
    const parts = {
      boom: { stroke: [70, 80, 90], width: 2.5 },
      arm: { stroke: [70, 80, 90], width: 2.5 },
      bucket: { stroke: [70, 80, 90], width: 2.5 },
      boom_cylinder: { stroke: [224, 138, 0], width: 4 },
      arm_cylinder: { stroke: [224, 138, 0], width: 4 },
      bucket_cylinder: { stroke: [224, 138, 0], width: 4 },
      linkage: { stroke: [140, 60, 160], width: 2 },
    };
    fixture.forEach((instant, k) => {
      // Earlier instants are lighter; the last is drawn in full.
      const alpha = fixture.length > 1 ? 0.25 + 0.75 * k / (fixture.length - 1) : 1;
      for (const [part, style] of Object.entries(parts)) {
        if (!instant.outlines[part]) continue;  // a joint machine has no cylinders or linkage
        add({
          label: part + ' at ' + instant.t.toFixed(2) + ' s',
          stroke: 'rgba(' + style.stroke.join(',') + ',' + alpha.toFixed(3) + ')',
          width: style.width,
        }, instant.outlines[part]);
      }
    });
    // The line the program asks for: the polyline through the nodes (Figs. 1, 3, 4), or CPC's path.
    const nodes = MARKS.nodes;
    const planned = MARKS.planned_path[0].length >= 2 ? MARKS.planned_path : nodes[0].length >= 2 ? nodes : null;
    const path = data.tool_path;
    add({ label: 'tool path', stroke: '#0b62d6', width: 2.5 }, path);
    if (planned) {  // over the tool path, thin, so that both show where they meet
      add({ label: 'planned line', stroke: '#111', width: 1.2, dash: [5, 4] }, planned);
      drawn.plannedLine = planned[0].length;
    }
    if (data.simulation) {
      add({ label: 'simulated tool path', stroke: '#e4572e', width: 1.5, dash: [6, 4] },
        [data.simulation.series.tool_x, data.simulation.series.tool_y]);
    }
    if (path[0].length) {
      // Markers as outlines in metres, so that they scale with the view: a circle at the start,
      // a square at the end.
      const radius = 0.012 * Math.max(e.x1 - e.x0, e.y1 - e.y0);
      const marker = (x, y, corners, turn) => {
        const xs = [], ys = [];
        for (let i = 0; i <= corners; i++) {
          const angle = turn + 2 * Math.PI * i / corners;
          xs.push(x + radius * Math.cos(angle));
          ys.push(y + radius * Math.sin(angle));
        }
        return [xs, ys];
      };
      const last = path[0].length - 1;
      add({ label: 'start', stroke: '#0b62d6', width: 2 }, marker(path[0][0], path[1][0], 24, 0));
      add({ label: 'end', stroke: '#0b62d6', width: 2.5 }, marker(path[0][last], path[1][last], 4, Math.PI / 4));
    }

    // Equal scales: one metre is as many pixels along x as along y.
    function equalRanges(u) {
      const width = u.bbox && u.bbox.width > 0 ? u.bbox.width : u.width - 80;
      const height = u.bbox && u.bbox.height > 0 ? u.bbox.height : u.height - 60;
      const perPixel = Math.max((e.x1 - e.x0) / width, (e.y1 - e.y0) / height);
      const cx = (e.x0 + e.x1) / 2;
      const cy = (e.y0 + e.y1) / 2;
      return {
        x: [cx - perPixel * width / 2, cx + perPixel * width / 2],
        y: [cy - perPixel * height / 2, cy + perPixel * height / 2],
      };
    }
    // The nodes (numbered when few enough to read) and PTP1's programmed velocities (r, g) as
    // arrows, the fastest 12% of the view long, drawn over the lines in canvas pixels.
    const velocities = MARKS.velocities;
    const fastest = Math.max(...velocities[0].map((vx, k) => Math.hypot(vx, velocities[1][k])), 0);
    const longest = 0.12 * Math.max(e.x1 - e.x0, e.y1 - e.y0);
    function drawNodes(u) {
      const context = u.ctx;
      const px = (x) => u.valToPos(x, 'x', true);
      const py = (y) => u.valToPos(y, 'y', true);
      const scale = devicePixelRatio;
      context.save();
      context.font = Math.round(11 * scale) + 'px system-ui, sans-serif';
      context.lineWidth = 1.8 * scale;
      let arrows = 0;
      velocities[0].forEach((vx, k) => {
        const vy = velocities[1][k];
        if (!(fastest > 0) || k >= nodes[0].length) return;
        const x0 = px(nodes[0][k]), y0 = py(nodes[1][k]);
        const x1 = px(nodes[0][k] + vx / fastest * longest), y1 = py(nodes[1][k] + vy / fastest * longest);
        const angle = Math.atan2(y1 - y0, x1 - x0), head = 7 * scale;
        context.strokeStyle = context.fillStyle = ARROW_COLOR;
        context.beginPath();
        context.moveTo(x0, y0);
        context.lineTo(x1, y1);
        context.stroke();
        context.beginPath();
        context.moveTo(x1, y1);
        context.lineTo(x1 - head * Math.cos(angle - 0.4), y1 - head * Math.sin(angle - 0.4));
        context.lineTo(x1 - head * Math.cos(angle + 0.4), y1 - head * Math.sin(angle + 0.4));
        context.closePath();
        context.fill();
        arrows += 1;
      });
      const numbered = nodes[0].length <= 30;
      context.fillStyle = NODE_COLOR;
      nodes[0].forEach((x, k) => {
        context.beginPath();
        context.arc(px(x), py(nodes[1][k]), 4 * scale, 0, 2 * Math.PI);
        context.fill();
        if (numbered) context.fillText(String(k), px(x) + 6 * scale, py(nodes[1][k]) - 6 * scale);
      });
      context.restore();
      drawn.nodes = nodes[0].length;
      drawn.arrows = arrows;
    }

    const heightOf = (width) => Math.round(Math.min(760, Math.max(320, (width - 80) * (e.y1 - e.y0) / (e.x1 - e.x0) + 60)));
    const times = fixture.map((instant) => instant.t.toFixed(2)).join(', ');
    const marksCaption = (nodes[0].length ? 'Pink dots: the ' + nodes[0].length + ' nodal points' +
        (nodes[0].length <= 30 ? ', numbered from 0' : '') + '. ' : '') +
      (planned ? 'Dashed black: the planned line (' + (MARKS.planned_path[0].length >= 2 ? 'the programmed path' : 'straight between the nodes') + '). ' : '') +
      (velocities[0].length > 0 && fastest > 0 ? 'Green arrows: the programmed velocities (speed r, heading g) at the nodes, the fastest (' +
        fixed(fastest, 3) + ' m/s) ' + fixed(longest, 2) + ' m long. ' : '');
    const fencesCaption = FENCES.length ? 'Hatched red: the program\'s fences, hatched on the side no guarded part may enter (' +
      FENCES.map((f) => f.label).join('; ') + '); the red ring on each is its closest approach, the guarded part\'s nearest point, ' +
      'with its clearance. ' : '';
    const caption = marksCaption + fencesCaption + 'Blue: the tool tip’s path (circle: start, square: end). The fixture at t = ' + times +
        ' s, lighter when earlier: boom, arm and bucket in grey, ' +
        (JOINTS ? '' : 'the three cylinders in orange, the bucket linkage (rocker and link) in purple, ') +
        'the base in dark grey, the ground in brown' +
        (design.length ? '; the design profile in green, the existing ground dashed in light brown' : '') +
        '. Equal scales on both axes.';
    const plot = addChart(grid, caption, (width, height) => ({
      title: 'Tool path and fixture (machine frame, m)',
      mode: 2,
      width,
      height,
      legend: { show: false },
      cursor: { drag: { x: false, y: false }, points: { show: false } },
      scales: {
        x: { time: false, range: (u) => equalRanges(u).x },
        y: { range: (u) => equalRanges(u).y },
      },
      axes: [{ label: 'x, m' }, { label: 'y, m', size: 56 }],
      hooks: { drawClear: [drawFenceAreas], draw: [drawNodes, drawFenceMarks] },
      series: [{}].concat(lines),
    }), plotData, heightOf);
    // The plot box is known once the chart is laid out: range the scales again against it.
    plot.setData(plot.data);
  }

  function resize() {
    for (const chart of charts) {
      const width = Math.max(320, chart.figure.clientWidth);
      chart.plot.setSize({ width, height: chart.heightOf(width) });
      if (chart.plot.mode === 2) chart.plot.setData(chart.plot.data);
    }
  }

  // Greys the time after a stop, where the errors are the drives coming to rest, not tracking.
  function greyAfterStop(u) {
    const x0 = u.valToPos(data.simulation.metrics.stop_time, 'x', true);
    u.ctx.save();
    u.ctx.fillStyle = 'rgba(120, 120, 120, 0.22)';
    u.ctx.fillRect(x0, u.bbox.top, Math.max(0, u.bbox.left + u.bbox.width - x0), u.bbox.height);
    u.ctx.restore();
    drawn.greyedAfter = data.simulation.metrics.stop_time;
  }

  // ---- The closed loop (exmo simulate): the paper's Fig. 6, metrics and events ----
  function simulationSection() {
    const sim = data.simulation;
    if (!sim) return;
    const m = sim.metrics;
    const grid = section('Closed loop: set point, actual length, error and controller output (the paper’s Fig. 6)', true);
    const t = sim.series.t;
    const measured = m.stopped ? ' (up to the stop at ' + fixed(m.stop_time, 3) + ' s; greyed after it, where the drives come to rest)' : '';
    for (const drive of DRIVES) {
      const g = sim.gains[drive];
      const caption = 'PI: Kreg = ' + fixed(g.Kreg, 2) + ', Tireg = ' + fixed(g.Tireg, 3) + ' s, Tdreg = ' +
        fixed(g.Tdreg, 3) + ' s; error rms ' + fixed(m.rms_error[drive] * 1e3, 2) + ' mm, max ' +
        fixed(m.max_error[drive] * 1e3, 2) + ' mm' + measured + '. The set point is drawn dashed over the actual length; ' +
        'the error, set point less actual, is on its own axis in mm';
      const setPoint = sim.series.set_point[drive], actual = sim.series.actual[drive];
      const error = setPoint.map((value, k) => (value - actual[k]) * 1e3);
      addChart(grid, caption, (width, height) => ({
        title: drive + ' cylinder: set point, actual, error, controller output',
        width,
        height,
        hooks: m.stopped ? { drawClear: [greyAfterStop] } : {},
        cursor: { sync: { key: SYNC_KEY } },
        scales: { x: { time: false }, u: { range: [-100, 100] } },
        axes: [
          { label: 't, s' },
          { label: 'L, m', size: 64, values: (u, ticks) => ticks.map((v) => v.toFixed(3)) },
          { label: 'error, mm', scale: 'mm', side: 1, size: 56, grid: { show: false } },
          { label: 'output, %', scale: 'u', side: 1, size: 56, grid: { show: false } },
        ],
        series: [
          { label: 't, s', value: (u, v) => (v == null ? '–' : v.toFixed(3)) },
          { label: 'actual', stroke: DRIVE_COLORS[drive], width: 2.5, points: { show: false } },
          { label: 'set point', stroke: '#111', dash: [6, 4], width: 1.5, points: { show: false } },
          { label: 'error, mm', stroke: '#9c27b0', width: 1, scale: 'mm', points: { show: false },
            value: (u, v) => (v == null ? '–' : v.toFixed(2)) },
          { label: 'output', stroke: '#ff7f0e', width: 1, scale: 'u', points: { show: false } },
        ],
      }), [t, actual, setPoint, error, sim.series.output_percent[drive]], () => FIG6_HEIGHT);
    }
    const facts = [
      ['tool off the planned path', fixed(m.path_deviation_max * 1e3, 1) + ' mm at most'],
      ['peak pump flow', fixed(m.peak_pump_flow * 60e3, 1) + ' of ' + fixed(m.pump_flow_limit * 60e3, 1) + ' l/min'],
      ['flow sharing', m.flow_sharing.periods + ' periods (' + fixed(m.flow_sharing.time, 2) + ' s), flows cut to ' +
        fixed(m.flow_sharing.min_ratio * 100, 0) + '% at most'],
      ['time scaling', m.time_scaling.periods === 0 ? 'none: the set points kept the plan\'s pace'
        : 'the set points took ' + fixed(m.time_scaling.motion_time, 2) + ' s for the plan\'s ' +
          fixed(m.time_scaling.plan_duration, 2) + ' s, at ' + fixed(m.time_scaling.min_rate * 100, 0) +
          '% of its pace at the least (when and why: the time_scaling events below)'],
      ['settling', m.settling_time == null ? 'not settled' : fixed(m.settling_time, 2) + ' s after the last set point'],
      ['result', m.stopped ? 'STOPPED at ' + fixed(m.stop_time, 3) + ' s (exmo simulate exits 3)' : 'ran through, no stop'],
    ];
    root.append(element('dl', { class: 'summary simulation' },
      facts.flatMap(([key, value]) => [element('dt', {}, key), element('dd', {}, value)])));
    if (m.events.length) {
      root.append(element('h3', {}, 'Events'));
      root.append(element('ul', { class: 'events' }, m.events.map((e) =>
        element('li', {}, fixed(e.time, 3) + ' s — ' + e.kind + ': ' + e.detail))));
    }
  }

  header();
  cylinderCharts();
  motionCharts();
  xyView();
  simulationSection();
  let pending = null;
  window.addEventListener('resize', () => {
    clearTimeout(pending);
    pending = setTimeout(resize, 100);
  });
  window.exmoReport = { charts: charts.length, marks: drawn, ready: true };
  document.documentElement.dataset.exmoCharts = String(charts.length);
})();
