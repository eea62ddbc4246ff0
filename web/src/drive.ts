// Moving the fixture by hand, as an operator at the paper's desk does: keys (or a gamepad's
// sticks) work the three levers, and each sampling period every cylinder moves at its lever's
// share of its speed limit. The motion on screen is kinematic and kept inside what a table may
// hold: within the strokes (braking ahead of their ends), the speed and acceleration limits and
// the pump output, each with a margin. While recording, the valve commands that give those
// speeds in the simulated plant (its valve law, dead band and all) are recorded too, for the
// server to drive the simulated valves with (`POST /api/teach`, as `exmo teach` does).
import type { Machine, Triple } from './api';
import { coordinateRanges, coordinateUnit } from './desk';

export const SAMPLE_TIME = 0.01;
/** Shares of the speed and pump limits the hand motion may use. */
const LIMIT_SHARE = 0.8;
/** Share of the acceleration limits: smaller, since the simulated valves (their lag, and the dead
 * band a closing spool passes) stop a cylinder about twice as sharply as the motion on screen, and
 * a decimated replay's cubics change speed a little more sharply than the recording did. */
const ACCELERATION_SHARE = 0.3;
/** Share of the pump's output the speeds may draw at most while they change. */
const PUMP_CEILING = 0.95;
/** m; how near a stroke's end the hand motion may come. */
const STROKE_MARGIN = 0.002;
const DEADZONE = 0.15;

/** The keys of the three levers: extend, retract. */
export const LEVER_KEYS: Record<string, [number, number]> = {
  q: [0, 1], a: [0, -1], w: [1, 1], s: [1, -1], e: [2, 1], d: [2, -1],
};

/** Columns t, boom, arm, bucket: cylinder lengths (m) or valve commands in [−1, 1]. */
export interface Recording { t: number[]; boom: number[]; arm: number[]; bucket: number[] }

/** What a recording session gives: where it started, the motion on screen and the levers. */
export interface Session { start: Triple; positions: Recording; levers: Recording }

export class HandDrive {
  position: Triple;
  private velocity: Triple = [0, 0, 0];
  private readonly held = new Map<string, [number, number]>();
  private timer: number | null = null;
  private last = 0;
  private pending = 0;
  /** The recording, while recording. */
  recording: Recording | null = null;
  private valveCommands: Recording | null = null;
  private origin: Triple = [0, 0, 0];
  onMove: (position: Triple) => void = () => {};

  constructor(private machine: Machine, position: Triple) {
    this.position = [...position];
  }

  setMachine(machine: Machine, position: Triple): void {
    this.machine = machine;
    this.position = [...position];
    this.velocity = [0, 0, 0];
  }

  /** The strokes (or a joint machine's joint limits) the hand motion keeps inside. */
  range(drive: number): [number, number] {
    const [low, high] = coordinateRanges(this.machine)[drive];
    return [low + STROKE_MARGIN, high - STROKE_MARGIN];
  }

  /** Sets one cylinder directly (a slider); not while recording, whose motion must be smooth. */
  set(drive: number, length: number): void {
    if (this.recording) return;
    const [low, high] = this.range(drive);
    this.position[drive] = Math.min(high, Math.max(low, length));
    this.onMove(this.position);
  }

  press(key: string): boolean {
    const lever = LEVER_KEYS[key.toLowerCase()];
    if (!lever) return false;
    this.held.set(key.toLowerCase(), lever);
    this.startTimer();
    return true;
  }

  release(key: string): boolean {
    return this.held.delete(key.toLowerCase());
  }

  /** Starts moving by the levers: a gamepad was connected, whose sticks are read every period. */
  wake(): void {
    this.startTimer();
  }

  startRecording(): void {
    this.recording = { t: [], boom: [], arm: [], bucket: [] };
    this.valveCommands = { t: [], boom: [], arm: [], bucket: [] };
    this.origin = [...this.position];
    this.sample();
    this.startTimer();
  }

  stopRecording(): Session | null {
    const positions = this.recording, levers = this.valveCommands;
    this.recording = null;
    this.valveCommands = null;
    if (!positions || !levers) return null;
    // The levers are back at rest at the last sample.
    this.pushLevers(levers, (positions.t.length - 1) * SAMPLE_TIME, [0, 0, 0]);
    return { start: this.origin, positions, levers };
  }

  /** The valve command that moves the plant's cylinder `drive` at `speed`. */
  private command(drive: number, speed: number): number {
    const plant = this.machine.plant;
    if (!plant || speed === 0) return 0;
    const area = speed > 0 ? plant.extend_area[drive] : plant.retract_area[drive];
    const opening = Math.min(1, Math.abs(speed) * area / plant.valve_flow[drive]);
    return Math.sign(speed) * (plant.valve_dead_band + (1 - plant.valve_dead_band) * opening);
  }

  private pushLevers(levers: Recording, t: number, commands: Triple): void {
    levers.t.push(Number(t.toFixed(2)));
    levers.boom.push(Number(commands[0].toFixed(6)));
    levers.arm.push(Number(commands[1].toFixed(6)));
    levers.bucket.push(Number(commands[2].toFixed(6)));
  }

  private levers(): Triple {
    const levers: Triple = [0, 0, 0];
    for (const [drive, sign] of this.held.values()) levers[drive] += sign;
    for (const pad of navigator.getGamepads ? navigator.getGamepads() : []) {
      if (!pad) continue;
      // Left stick up/down: boom; right stick up/down: arm; left stick left/right: bucket.
      const axes = [-(pad.axes[1] ?? 0), -(pad.axes[3] ?? 0), pad.axes[0] ?? 0];
      axes.forEach((value, drive) => { if (Math.abs(value) > DEADZONE) levers[drive] += value; });
    }
    return levers.map((value) => Math.max(-1, Math.min(1, value))) as Triple;
  }

  private startTimer(): void {
    if (this.timer !== null) return;
    this.last = performance.now();
    this.pending = 0;
    this.timer = window.setInterval(() => this.tick(), SAMPLE_TIME * 1000);
  }

  private tick(): void {
    const now = performance.now();
    this.pending += (now - this.last) / 1000;
    this.last = now;
    // Whole sampling periods only, so that a recording's rows are exactly Ts apart.
    let steps = Math.min(10, Math.floor(this.pending / SAMPLE_TIME));
    this.pending -= steps * SAMPLE_TIME;
    let moved = false;
    while (steps-- > 0) moved = this.step() || moved;
    if (moved) this.onMove(this.position);
    const resting = this.velocity.every((v) => v === 0);
    if (resting && this.held.size === 0 && !this.recording && !this.gamepadActive()) {
      window.clearInterval(this.timer!);
      this.timer = null;
    }
  }

  private gamepadActive(): boolean {
    return (navigator.getGamepads ? navigator.getGamepads() : []).some((pad) => pad !== null);
  }

  /** One sampling period of motion; true when the fixture moved. */
  private step(): boolean {
    const h = this.machine.hydraulics;
    const joints = this.machine.joints;
    // A joint machine has no hydraulics: its joints' limits, in rad/s and rad/s².
    const maxSpeed = h ? h.max_speed : joints ? [joints.boom, joints.arm, joints.bucket].map((j) => j.max_speed) : [0.1, 0.1, 0.1];
    const fallback = coordinateUnit(this.machine) === 'rad' ? 1 : 0.5;
    const maxAcceleration = h ? h.max_acceleration
      : [joints?.boom, joints?.arm, joints?.bucket].map((j) => j?.max_acceleration ?? fallback);
    const levers = this.levers();
    const cylinders = this.machine.cylinders;
    const specs = cylinders ? [cylinders.boom, cylinders.arm, cylinders.bucket] : [];
    const flowOf = (speeds: number[]) =>
      speeds.reduce((sum, v, i) => sum + Math.abs(v) * (v > 0 ? specs[i].piston_area : specs[i].annulus_area), 0);
    const wanted = levers.map((lever, i) => {
      const [low, high] = this.range(i);
      const v = lever * LIMIT_SHARE * maxSpeed[i];
      // Brake ahead of the stroke's end: from v, stopping takes v²/2a.
      const room = v > 0 ? high - this.position[i] : this.position[i] - low;
      const braking = Math.sqrt(2 * ACCELERATION_SHARE * maxAcceleration[i] * Math.max(0, room - Math.abs(v) * SAMPLE_TIME));
      return Math.sign(v) * Math.min(Math.abs(v), braking);
    });
    // The pump shares its output before the speeds change, so that a share freed or taken (a
    // cylinder braking at its stroke's end, say) changes the others' speeds within their
    // acceleration limits too.
    if (h && h.pump_flow > 0 && cylinders) {
      const demand = flowOf(wanted), allowed = LIMIT_SHARE * h.pump_flow;
      if (demand > allowed) wanted.forEach((_, i) => { wanted[i] *= allowed / demand; });
    }
    const next = this.velocity.map((v, i) => {
      const change = ACCELERATION_SHARE * maxAcceleration[i] * SAMPLE_TIME;
      return v + Math.max(-change, Math.min(change, wanted[i] - v));
    }) as Triple;
    // On the way between two shares each within the output, the speeds may together draw a little
    // more; never more than the pump gives.
    if (h && h.pump_flow > 0 && cylinders && flowOf(next) > PUMP_CEILING * h.pump_flow) {
      const cut = PUMP_CEILING * h.pump_flow / flowOf(next);
      next.forEach((_, i) => { next[i] *= cut; });
    }
    let moved = false;
    next.forEach((v, i) => {
      const [low, high] = this.range(i);
      const position = Math.min(high, Math.max(low, this.position[i] + v * SAMPLE_TIME));
      this.velocity[i] = Math.abs(v) < 1e-7 ? 0 : (position - this.position[i]) / SAMPLE_TIME;
      if (position !== this.position[i]) moved = true;
      this.position[i] = position;
    });
    if (this.recording && this.valveCommands) {
      // The command for the period just moved, from the sample before it.
      this.pushLevers(this.valveCommands, (this.recording.t.length - 1) * SAMPLE_TIME,
        this.velocity.map((v, i) => this.command(i, v)) as Triple);
      this.sample();
    }
    return moved;
  }

  private sample(): void {
    const r = this.recording!;
    r.t.push(Number((r.t.length * SAMPLE_TIME).toFixed(2)));
    r.boom.push(Number(this.position[0].toFixed(6)));
    r.arm.push(Number(this.position[1].toFixed(6)));
    r.bucket.push(Number(this.position[2].toFixed(6)));
  }
}
