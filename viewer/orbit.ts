/**
 * The viewer's camera: an orbit around a target (yaw, pitch, distance) on docs/architecture.md's camera
 * convention. `frame()` starts from the library's framing (frameCamera: eye on +Z of the
 * bounding-box centre, bounding sphere + 10 % in view), so the first view is the CLI's; orbit by
 * left drag or one finger, pan by right or shift drag (two fingers move the midpoint), zoom by
 * wheel or pinch; arrow keys orbit and +/- zoom when the canvas has focus.
 */
import { type Camera, type Vec3, cameraBasis, frameCamera } from 'ccsubdiv';

export interface Box {
  min: Vec3;
  max: Vec3;
}

const MAX_PITCH = (89 * Math.PI) / 180;

export class Orbit {
  target: Vec3 = [0, 0, 0];
  distance = 1;
  yaw = 0;
  pitch = 0;
  fovDeg = 45;
  private box: Box = { min: [-1, -1, -1], max: [1, 1, 1] };
  private readonly pointers = new Map<number, { x: number; y: number }>();

  /** `changed` runs whenever the view moves (the viewer redraws). */
  constructor(private readonly changed: () => void) {}

  /** The framed view of a model with these bounds, as the CLI frames it. */
  frame(box: Box, width: number, height: number): void {
    this.box = box;
    const c = frameCamera(box.min, box.max, width, height);
    this.target = [...c.target];
    this.distance = Math.hypot(c.eye[0] - c.target[0], c.eye[1] - c.target[1], c.eye[2] - c.target[2]);
    this.yaw = 0;
    this.pitch = 0;
    this.fovDeg = c.fovDeg;
    this.changed();
  }

  /** The camera now; near and far enclose the model's bounding sphere (frameCamera's rule). */
  camera(width: number, height: number): Camera {
    const t = this.target;
    const d = this.distance;
    const cp = Math.cos(this.pitch);
    const eye: Vec3 = [t[0] + d * cp * Math.sin(this.yaw), t[1] + d * Math.sin(this.pitch), t[2] + d * cp * Math.cos(this.yaw)];
    return frameCamera(this.box.min, this.box.max, width, height, { eye, target: [...t], fovDeg: this.fovDeg });
  }

  attach(canvas: HTMLCanvasElement): void {
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
    canvas.addEventListener('pointerdown', (e) => {
      canvas.setPointerCapture(e.pointerId);
      this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
    });
    const up = (e: PointerEvent) => this.pointers.delete(e.pointerId);
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
    canvas.addEventListener('pointermove', (e) => {
      const p = this.pointers.get(e.pointerId);
      if (!p) return;
      const h = canvas.clientHeight || 1;
      if (this.pointers.size === 1) {
        const dx = e.clientX - p.x;
        const dy = e.clientY - p.y;
        if (e.pointerType !== 'touch' && (e.buttons & 2 || e.shiftKey)) this.pan(dx, dy, h);
        else this.rotate(dx, dy, h);
      } else if (this.pointers.size === 2) {
        // Two fingers: pinch zooms, the midpoint pans.
        const other = [...this.pointers.entries()].find(([id]) => id !== e.pointerId)![1];
        const before = Math.hypot(p.x - other.x, p.y - other.y);
        const after = Math.hypot(e.clientX - other.x, e.clientY - other.y);
        if (before > 0 && after > 0) this.zoom(before / after);
        this.pan((e.clientX - p.x) / 2, (e.clientY - p.y) / 2, h);
      }
      p.x = e.clientX;
      p.y = e.clientY;
    });
    canvas.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        const pixels = e.deltaY * (e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1);
        this.zoom(Math.exp(pixels * 0.0015));
      },
      { passive: false },
    );
    canvas.addEventListener('keydown', (e) => {
      const step = 0.05 * (canvas.clientHeight || 1);
      const keys: Record<string, () => void> = {
        ArrowLeft: () => this.rotate(-step, 0, canvas.clientHeight || 1),
        ArrowRight: () => this.rotate(step, 0, canvas.clientHeight || 1),
        ArrowUp: () => this.rotate(0, -step, canvas.clientHeight || 1),
        ArrowDown: () => this.rotate(0, step, canvas.clientHeight || 1),
        '+': () => this.zoom(0.9),
        '=': () => this.zoom(0.9),
        '-': () => this.zoom(1 / 0.9),
      };
      const k = keys[e.key];
      if (k) {
        e.preventDefault();
        k();
      }
    });
  }

  /** Drag by (dx, dy) CSS pixels on a view `h` pixels high: half a turn per view height. */
  rotate(dx: number, dy: number, h: number): void {
    this.yaw -= (Math.PI * dx) / h;
    this.pitch = Math.max(-MAX_PITCH, Math.min(MAX_PITCH, this.pitch + (Math.PI * dy) / h));
    this.changed();
  }

  /** Moves the target with the pointer: (dx, dy) pixels at the target's depth. */
  pan(dx: number, dy: number, h: number): void {
    const { right, up } = cameraBasis(this.camera(1, 1));
    const s = (2 * this.distance * Math.tan((this.fovDeg * Math.PI) / 360)) / h;
    for (let c = 0; c < 3; c++) this.target[c] = this.target[c]! - right[c]! * dx * s + up[c]! * dy * s;
    this.changed();
  }

  /** Distance × factor, kept between 1/100 and 100 times the model's size. */
  zoom(factor: number): void {
    const size = Math.max(
      1e-9,
      Math.hypot(this.box.max[0] - this.box.min[0], this.box.max[1] - this.box.min[1], this.box.max[2] - this.box.min[2]),
    );
    this.distance = Math.max(size * 0.01, Math.min(size * 100, this.distance * factor));
    this.changed();
  }
}
