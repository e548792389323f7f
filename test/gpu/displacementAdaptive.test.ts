/**
 * Adaptive tessellation of a displaced surface on the GPU (GpuDisplacement.encodeAdaptive)
 * against the CPU (adaptiveFactors and tessellateAdaptive given a DisplacedEvaluator):
 * - the factors (edges and faces, culling off) equal the CPU's on the displaced surface up to
 *   float32 rounding at an integer boundary, and differ from the smooth surface's;
 * - the output, index for index the CPU's tessellateAdaptive with the GPU's factors: the same
 *   triangles, positions within float32 rounding of the diagonal, normals as in the uniform test;
 * - culling: a flat grid whose smooth limit surface lies below the view, lifted into it by the
 *   map, is culled without the map and kept with it (CPU and GPU the same faces), and every face
 *   with a displaced sample on screen is kept.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, test } from 'vitest';
import { type DisplacementMap, DisplacedEvaluator, displacementBound } from '../../src/eval/displacement.js';
import { LimitEvaluator } from '../../src/eval/limit.js';
import { UVEvaluator, buildUVPlan } from '../../src/eval/uv.js';
import { type Camera, frameCamera, viewProjection } from '../../src/gpu/camera.js';
import { GpuDisplacement } from '../../src/gpu/displacement.js';
import { GpuSubdivision } from '../../src/gpu/subdivision.js';
import { makeCage, type Cage } from '../../src/mesh/cage.js';
import { parseObj } from '../../src/mesh/obj.js';
import { buildPlan } from '../../src/plan/plan.js';
import { tessellateAdaptive } from '../../src/tess/adaptive.js';
import { domainTriangles } from '../../src/tess/error.js';
import { type AdaptiveSettings, adaptiveFactors } from '../../src/tess/factors.js';
import { tessLayout } from '../../src/tess/uniform.js';
import { buildTopology } from '../../src/topology/build.js';
import { expectNoGpuErrors, NO_GPU, proceduralMap, testDevice } from './device.js';

const shapes = join(import.meta.dirname, '..', '..', '..', 'shared', 'meshes', 'opensubdiv');
const TAU = 2 * Math.PI;
const W = 320;
const H = 240;
const NO_CULL = { cullMargin: -1, backfaceCos: 2 };

let device: GPUDevice;
beforeAll(async () => {
  if (NO_GPU) return;
  device = (await testDevice()).device;
});
afterAll(() => device?.destroy());

interface Setup {
  cage: Cage;
  mesh: GpuSubdivision;
  uvGpu: GpuSubdivision;
  disp: GpuDisplacement;
  cpu: DisplacedEvaluator;
  smooth: LimitEvaluator;
  plan: ReturnType<typeof buildPlan>;
  base: ReturnType<typeof buildTopology>['level'];
  destroy: () => void;
}

function setup(cage: Cage, map: DisplacementMap, opts: { scale: number; vector?: boolean; mid?: number }): Setup {
  const plan = buildPlan(cage);
  const base = buildTopology(cage).level;
  const { uv, plan: uvPlan } = buildUVPlan(cage);
  const mesh = new GpuSubdivision(device, plan, base, { maxAdaptiveTriangles: 1 << 16 });
  const uvGpu = new GpuSubdivision(device, uvPlan, buildTopology(uv.cage).level);
  const disp = new GpuDisplacement(device, mesh, uvGpu, map, opts);
  mesh.setCage(cage.positions);
  uvGpu.setCage(uv.cage.positions);
  const smooth = new LimitEvaluator(plan, cage.positions);
  const cpu = new DisplacedEvaluator(smooth, new UVEvaluator(cage), map, opts);
  return { cage, mesh, uvGpu, disp, cpu, smooth, plan, base, destroy: () => (disp.destroy(), mesh.destroy(), uvGpu.destroy()) };
}

async function runGpu(s: Setup, settings: AdaptiveSettings) {
  return expectNoGpuErrors(device, async () => {
    const enc = device.createCommandEncoder();
    const t0 = performance.now();
    s.disp.encodeAdaptive(enc, settings);
    device.queue.submit([enc.finish()]);
    await device.queue.onSubmittedWorkDone();
    const ms = performance.now() - t0;
    return { stats: await s.mesh.readStats(), factors: await s.mesh.readFactors(), tess: await s.mesh.readTessellation(), ms };
  });
}

function view(camera: Camera, extra: Partial<AdaptiveSettings> = {}): AdaptiveSettings {
  return { viewProjection: viewProjection(camera, W, H), eye: camera.eye, width: W, height: H, errorPx: 0.5, ...extra };
}

function closedManifoldErrors(tris: Uint32Array): number {
  const directed = new Map<string, number>();
  for (let t = 0; t < tris.length; t += 3)
    for (let k = 0; k < 3; k++) {
      const key = `${tris[t + k]},${tris[t + ((k + 1) % 3)]}`;
      directed.set(key, (directed.get(key) ?? 0) + 1);
    }
  let bad = 0;
  for (const [key, n] of directed) {
    const [a, b] = key.split(',');
    if (n !== 1 || directed.get(`${b},${a}`) !== 1) bad++;
  }
  return bad;
}

describe.skipIf(NO_GPU)('GPU adaptive tessellation of a displaced surface = CPU', () => {
  const cases: [string, boolean, number][] = [
    ['scalar, mid 0.5', false, 0.5],
    ['vector', true, 0],
  ];
  test.each(cases)('catmark_cube, %s: factors, triangles, displaced vertices', { timeout: 240_000 }, async (_label, vector, mid) => {
    const file = join(shapes, 'catmark_cube.obj');
    const { cage } = parseObj(readFileSync(file, 'utf8'), { file });
    const map = proceduralMap(64, vector ? 3 : 1);
    const s = setup(cage, map, { scale: 0.15, vector, ...(mid ? { mid } : {}) });
    try {
      const camera = frameCamera([-0.6, -0.6, -0.6], [0.6, 0.6, 0.6], W, H, { eye: [1.6, 1.1, 2.0] });
      const settings = view(camera, NO_CULL);
      const got = await runGpu(s, settings);
      expect(got.stats.overflow).toBe(false);
      const layout = tessLayout(s.plan, s.base);
      const cpu = adaptiveFactors(s.plan, s.base, layout, s.cpu, settings);
      const smooth = adaptiveFactors(s.plan, s.base, layout, s.smooth, settings);
      let off = 0,
        differ = 0,
        fromSmooth = 0;
      const all = (f: { edge: Uint32Array; face: Uint32Array }) => [...f.edge, ...f.face];
      const g = all(got.factors),
        c = all(cpu),
        sm = all(smooth);
      for (let i = 0; i < g.length; i++) {
        off = Math.max(off, Math.abs(g[i]! - c[i]!));
        if (g[i] !== c[i]) differ++;
        if (g[i] !== sm[i]) fromSmooth++;
      }
      // The output: the CPU's tessellateAdaptive of the displaced surface with the GPU's factors.
      const want = tessellateAdaptive(s.plan, s.base, s.cpu, got.factors);
      expect(Array.from(got.tess.triangles)).toEqual(Array.from(want.triangles));
      expect(got.tess.positions.length).toBe(want.positions.length);
      const lo = [Infinity, Infinity, Infinity],
        hi = [-Infinity, -Infinity, -Infinity];
      for (let i = 0; i < want.positions.length; i++) {
        lo[i % 3] = Math.min(lo[i % 3]!, want.positions[i]!);
        hi[i % 3] = Math.max(hi[i % 3]!, want.positions[i]!);
      }
      const diag = Math.hypot(hi[0]! - lo[0]!, hi[1]! - lo[1]!, hi[2]! - lo[2]!);
      const plain = tessellateAdaptive(s.plan, s.base, s.smooth, got.factors);
      // Each vertex's (ptex, u, v) (domainTriangles lists the triangles' corners in output order).
      const dt = domainTriangles(s.plan, s.base, { factors: got.factors });
      const param = new Float64Array(want.positions.length);
      for (let t = 0; t < want.triangles.length; t++) param.set(dt.subarray(3 * t, 3 * t + 3), 3 * want.triangles[t]!);
      let perr = 0,
        nerr = 0,
        nearErr = 0,
        cornerErr = 0,
        moved = 0;
      for (let i = 0; i < want.positions.length / 3; i++) {
        let dot = 0;
        for (let k = 0; k < 3; k++) {
          perr = Math.max(perr, Math.abs(got.tess.positions[3 * i + k]! - want.positions[3 * i + k]!));
          moved = Math.max(moved, Math.abs(got.tess.positions[3 * i + k]! - plain.positions[3 * i + k]!));
          dot += got.tess.normals[3 * i + k]! * want.normals[3 * i + k]!;
        }
        const e = (Math.acos(Math.min(1, dot)) * 180) / Math.PI;
        // Ptex corners (one-sided differences, CORNER_STEP) and their neighbourhood (within 0.1
        // in u and v): at the cube's valence-3 vertices the limit's derivatives vanish, so the
        // float32 differences (step 1e-4) keep fewer digits there; the vector frame (∂P/∂U)
        // more so than the normal.
        const u = param[3 * i + 1]!,
          v = param[3 * i + 2]!;
        const du = Math.min(u, 1 - u),
          dv = Math.min(v, 1 - v);
        if (du === 0 && dv === 0) cornerErr = Math.max(cornerErr, e);
        else if (du < 0.1 && dv < 0.1) nearErr = Math.max(nearErr, e);
        else nerr = Math.max(nerr, e);
      }
      console.log(
        `adaptive displaced catmark_cube (${_label}): ${g.length} factors, ${differ} differ from the CPU's (max ${off}), ${fromSmooth} from the smooth surface's; ` +
          `${want.positions.length / 3} vertices, ${want.triangles.length / 3} triangles (smooth factors: ${(() => {
            let t = 0;
            for (const f of smooth.face) t += f;
            return t;
          })()} Σm); ` +
          `position error ${(perr / diag).toExponential(2)} × diagonal, normal error ${nerr.toFixed(4)}° (within 0.1 of a ptex corner ${nearErr.toFixed(3)}°, on one ${cornerErr.toFixed(3)}°), moved ${moved.toFixed(3)}; GPU ${got.ms.toFixed(0)} ms`,
      );
      // Factors: the CPU's on the displaced surface (float32 vs float64 at an integer boundary), not the smooth surface's.
      expect(off).toBeLessThanOrEqual(1);
      expect(differ).toBeLessThanOrEqual(Math.ceil(0.02 * g.length));
      expect(fromSmooth).toBeGreaterThan(0.25 * g.length);
      // Vertices: DisplacedEvaluator's, to float32 precision; and really displaced.
      expect(perr / diag).toBeLessThan(2e-6);
      expect(nerr).toBeLessThan(0.05);
      expect(nearErr).toBeLessThan(0.5);
      expect(cornerErr).toBeLessThan(0.1);
      expect(moved).toBeGreaterThan(0.05);
      expect(closedManifoldErrors(got.tess.triangles)).toBe(0);
    } finally {
      s.destroy();
    }
  });
});

describe.skipIf(NO_GPU)('culling bounds grown by the map', () => {
  test('flat grid below the view, lifted into it by the map: kept with the map (CPU = GPU), culled without', {
    timeout: 240_000,
  }, async () => {
    // A 4×12 grid on z = 0 (limit UV = xy), displaced up by 0.5·h, h ∈ [0.25, 0.75]: the
    // displaced surface lies in z ∈ [0.125, 0.375]; the camera looks along +x at z = 0.3, y = 0.5
    // with a 6° field of view, so the smooth surface is below the frustum (with its margin).
    const n = 4;
    const rows = 12; // y ∈ [0, 3]: the faces beyond y ≈ 1.2 are out of view even grown by the bound
    const pos: number[] = [];
    const uvs: number[] = [];
    for (let j = 0; j <= rows; j++) for (let i = 0; i <= n; i++) pos.push(i / n, j / n, 0), uvs.push(i / n, j / n);
    const faces: number[][] = [];
    for (let j = 0; j < rows; j++)
      for (let i = 0; i < n; i++) faces.push([j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i]);
    const cage = makeCage(pos, faces, { faceVarying: 'none' });
    cage.uvs = Float64Array.from(uvs);
    cage.faceUVs = Uint32Array.from(faces.flat());
    const R = 64;
    const data = new Float32Array(R * R);
    for (let y = 0; y < R; y++)
      for (let x = 0; x < R; x++) data[y * R + x] = 0.5 + 0.25 * Math.sin(TAU * ((x + 0.5) / R)) * Math.cos(TAU * (1 - (y + 0.5) / R));
    const map = { width: R, height: R, channels: 1, data };
    const scale = 0.5;
    const s = setup(cage, map, { scale });
    try {
      expect(s.disp.bound).toBeCloseTo(displacementBound(map, { scale }), 6);
      expect(s.cpu.bound).toBeCloseTo(scale * 0.75, 3);
      const camera: Camera = { eye: [-2.5, 0.5, 0.3], target: [0, 0.5, 0.3], fovDeg: 6 };
      const settings = view(camera, { backfaceCos: 2 });
      const layout = tessLayout(s.plan, s.base);
      const smooth = adaptiveFactors(s.plan, s.base, layout, s.smooth, settings);
      const cpu = adaptiveFactors(s.plan, s.base, layout, s.cpu, settings);
      const got = await runGpu(s, settings);
      const kept = (f: Uint32Array) => Array.from(f, (m, i) => (m > 0 ? i : -1)).filter((i) => i >= 0);
      // Which faces have a displaced sample on screen (the CPU's displaced surface, a 9×9 grid per face).
      const vp = settings.viewProjection;
      const out = new Float64Array(12);
      const visible: number[] = [];
      for (let f = 0; f < faces.length; f++) {
        let seen = false;
        for (let j = 0; j <= 8 && !seen; j++)
          for (let i = 0; i <= 8 && !seen; i++) {
            s.cpu.evaluate(f, i / 8, j / 8, out);
            const [x, y, z] = [out[0]!, out[1]!, out[2]!];
            const cw = vp[3]! * x + vp[7]! * y + vp[11]! * z + vp[15]!;
            const cx = (vp[0]! * x + vp[4]! * y + vp[8]! * z + vp[12]!) / cw;
            const cy = (vp[1]! * x + vp[5]! * y + vp[9]! * z + vp[13]!) / cw;
            seen = cw > 0 && Math.abs(cx) <= 1 && Math.abs(cy) <= 1;
          }
        if (seen) visible.push(f);
      }
      console.log(
        `culling with the map's bound ${s.cpu.bound.toFixed(3)}: smooth surface keeps ${kept(smooth.face).length}/${faces.length} faces, displaced CPU ${kept(cpu.face).length}, GPU ${kept(got.factors.face).length}; ${visible.length} faces have displaced samples on screen; GPU ${got.stats.triangles} triangles`,
      );
      expect(kept(smooth.face)).toEqual([]);
      expect(visible.length).toBeGreaterThan(0);
      for (const f of visible) expect(got.factors.face[f]).toBeGreaterThan(0);
      expect(kept(got.factors.face)).toEqual(kept(cpu.face));
      // The bound is a bound, not "keep everything": the faces far to the side stay culled.
      expect(kept(cpu.face).length).toBeLessThan(faces.length / 2);
      expect(got.stats.triangles).toBeGreaterThan(0);
    } finally {
      s.destroy();
    }
  });
});
