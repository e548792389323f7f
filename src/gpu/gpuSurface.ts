/// <reference types="@webgpu/types" />
/**
 * One surface façade: a cage's limit surface on the GPU with everything that goes with it —
 * the plan and its descent, the mesh's GpuSubdivision, the UV cage's plan and GpuSubdivision
 * where the cage has UVs, an optional GpuDisplacement, the framing (bounds, a default camera)
 * and the read-back as the CLI writes it. The CLI, the viewer, the benchmarks and the tests
 * wire these through here instead of by hand.
 *
 * Two halves: `planSurface` is the CPU work (no device; keep it to rebuild the GPU half after a
 * device loss), `new GpuSurface(device, plan)` uploads it. `prepareSurface` does both.
 */
import { DisplacedEvaluator, type DisplacementMap } from '../eval/displacement.js';
import { DescentEvaluator } from '../eval/descentEval.js';
import { LimitEvaluator } from '../eval/limit.js';
import { type UVPlan, buildUVPlan, uvSamples } from '../eval/uv.js';
import type { Cage } from '../mesh/cage.js';
import { CcError } from '../mesh/errors.js';
import { type Descent, compileDescent } from '../plan/descent.js';
import { FaceKind, type Plan, type PlanOptions, buildPlan } from '../plan/plan.js';
import { type UVCageOptions, hasUVs } from '../refine/faceVarying.js';
import { type NormalCage, type NormalTessellation, normalCage, tessellateNormalsAdaptive } from '../tess/hardEdges.js';
import type { Tessellation } from '../tess/uniform.js';
import { type UVTessellation, tessellateUVAdaptive } from '../tess/uv.js';
import { uvWeldable } from '../tess/uvWeld.js';
import { type Camera, type Vec3, bounds, frameCamera, viewProjection } from './camera.js';
import { GpuResources } from './dispatch.js';
import { GpuDisplacement, type GpuDisplacementOptions } from './displacement.js';
import type { SurfaceBuffers } from './render.js';
import {
  GpuSubdivision,
  type AdaptiveTessellationSettings,
  type EncodedTessellation,
  type GpuSubdivisionOptions,
  type TessellationSettings,
} from './subdivision.js';
import { bufferWithData, uploadUVs } from './surface.js';
import { type TexturedBuffers, TexturedOutput } from './texturedOutput.js';

export type Box = { min: Vec3; max: Vec3 };

export interface SurfacePlanOptions extends PlanOptions {
  /**
   * The UV channel: true (the default where the cage has vt), false (none), or the UV cage's
   * options (its face-varying interpolation `mode`). Ignored for a cage without UVs, except that
   * asking for a mode there is an error.
   */
  uvs?: boolean | Omit<UVCageOptions, 'file' | 'boundary' | 'creasing' | 'triangles'>;
}

/** The CPU half of a surface: what `planSurface` builds, reusable for any number of devices. */
export interface SurfacePlan {
  /** The cage with the plan's options (overrides applied). */
  cage: Cage;
  plan: Plan;
  descent: Descent;
  /** The UV cage, its plan and descent; null without UVs. */
  uv: (UVPlan & { descent: Descent }) | null;
  /** The cage has triangles or n-gons: their ptex faces get K/2, so K must be even. */
  nonQuads: boolean;
  /** Milliseconds spent on each step (for reports; the descent is compiled on first use). */
  ms: { plan: number; descent: number; uv: number };
}

const now = () => (typeof performance !== 'undefined' ? performance.now() : Date.now());

/** Plans a cage's surface (and its UV channel): the CPU work, no device. Errors are `CcError`s naming `opts.file`. */
export function planSurface(cage: Cage, opts: SurfacePlanOptions = {}): SurfacePlan {
  const { uvs, ...planOpts } = opts;
  let t = now();
  const plan = buildPlan(cage, planOpts);
  const ms = { plan: now() - t, descent: 0, uv: 0 };
  const withOptions = { ...cage, options: plan.options };
  if (typeof uvs === 'object' && uvs.mode !== undefined && !hasUVs(cage)) {
    throw new CcError(
      'option',
      'a UV interpolation mode needs a cage with texture coordinates (vt with per-corner indices)',
      opts.file !== undefined ? { file: opts.file } : {},
    );
  }
  let uv: SurfacePlan['uv'] = null;
  if (uvs !== false && hasUVs(cage)) {
    t = now();
    const u = buildUVPlan(withOptions, {
      ...(typeof uvs === 'object' ? uvs : {}),
      ...(opts.finestLevel !== undefined ? { finestLevel: opts.finestLevel } : {}),
      ...(opts.file !== undefined ? { file: opts.file } : {}),
      ...(opts.onProgress ? { onProgress: (stage: string, f: number) => opts.onProgress!(`uv ${stage}`, f) } : {}),
    });
    ms.uv = now() - t;
    let uvDescent: Descent | undefined;
    uv = {
      ...u,
      get descent() {
        return (uvDescent ??= compileDescent(u.plan));
      },
    };
  }
  const nonQuads = plan.faceKind.some((k) => k === FaceKind.Triangle || k === FaceKind.Ngon);
  // The descent (the GPU's tables) only when a GpuSurface asks: the CPU tessellators need none.
  let descent: Descent | undefined;
  return {
    cage: withOptions,
    plan,
    get descent() {
      if (!descent) {
        const t0 = now();
        descent = compileDescent(plan, opts.onProgress ? { onProgress: opts.onProgress } : {});
        ms.descent = now() - t0;
      }
      return descent;
    },
    uv,
    nonQuads,
    ms,
  };
}

/** A displacement map and its options (scale, mid, vector, adaptive capacity). */
export interface SurfaceDisplacement extends GpuDisplacementOptions {
  map: DisplacementMap;
}

export interface GpuSurfaceOptions {
  /** Options of the mesh's GpuSubdivision (budgets, test hooks); its descent is the plan's. */
  gpu?: Omit<GpuSubdivisionOptions, 'descent'>;
  /** Displace the surface by this map from the start (see setDisplacement). */
  displacement?: SurfaceDisplacement;
}

export type PrepareSurfaceOptions = SurfacePlanOptions & GpuSurfaceOptions;

export interface SurfaceTessellationSettings extends TessellationSettings {
  /** Run the UV cage's pass at the same K (default true where the surface has UVs). */
  uvs?: boolean;
  /** Displace the output (default true where a map is set; needs and runs the UV pass). */
  displace?: boolean;
  /**
   * Also weld the mesh's output and its UVs into the textured output (`texturedBuffers`: one
   * vertex per UV vertex with position, normal and uv; default false). Needs the UV pass. With
   * `hardEdges` as well, its normals are split too: one vertex per (position, normal side, UV
   * vertex), from the textured normal cage's passes (tess/hardEdges.ts `normalCage(base, uvBase)`).
   */
  textured?: boolean;
  /**
   * Also make the hard-edged output (`hardEdgeBuffers`: one vertex per (position, normal side),
   * the normal split along infinitely sharp creases and at corners; default false): the normal
   * cage's passes at the K used and the normal weld — and with `textured`, the textured output's
   * normals split likewise. With a displacement, the normal cage's output is displaced too: each
   * side's normal is the displaced surface's seen from that side's faces (positions the mesh's).
   */
  hardEdges?: boolean;
}

export interface EncodedSurface extends EncodedTessellation {
  /** The UV output matches the mesh's (the UV pass ran at the K used). */
  uvs: boolean;
  /** The displacement pass ran. */
  displaced: boolean;
  /** The textured output was welded (`texturedBuffers`). */
  textured: boolean;
  /** The hard-edged output is current (`hardEdgeBuffers`). */
  hardEdges: boolean;
}

/** Where a frame is seen from: the camera, its matrix, and the adaptive pass's settings at `errorPx`. */
export interface FramedView {
  camera: Camera;
  viewProjection: Float32Array;
  width: number;
  height: number;
  settings: AdaptiveTessellationSettings;
}

type LastEncode = { mode: 'uniform'; encoded: EncodedSurface } | { mode: 'adaptive'; displaced: boolean };

/** Plans `cage` and uploads it to `device`: `new GpuSurface(device, planSurface(cage, opts), opts)`. */
export function prepareSurface(device: GPUDevice, cage: Cage, opts: PrepareSurfaceOptions = {}): GpuSurface {
  return new GpuSurface(device, planSurface(cage, opts), opts);
}

export class GpuSurface {
  /** The positions' passes. */
  readonly mesh: GpuSubdivision;
  private uvPasses: GpuSubdivision | null = null;
  private disp: GpuDisplacement | null = null;
  /** The map and options of `disp`, for the split normals' own displacement (GPU) and the CPU's (adaptive). */
  private dispSource: SurfaceDisplacement | null = null;
  /** Per split-normal passes (the normal cage's, the textured normal cage's): their displacement as the mesh's, made on first use. */
  private normalDisps = new Map<GpuSubdivision, GpuDisplacement>();
  private last: LastEncode | null = null;
  private box: Box | null = null;
  private uvEvaluator: LimitEvaluator | null = null;
  private uploaded: { uvs: GPUBuffer; uvIndices: GPUBuffer; uvStride: number; destroy(): void } | null = null;
  /** Made on first use (a textured encode or weldAdaptiveUVs). */
  private texturedOutput: TexturedOutput | null = null;
  /** Whether the last encode's output is in `texturedOutput` (or, with split normals, `shadedTexturedOutput`). */
  private texturedCurrent = false;
  /** The textured normal cage (split by hard edges and UV seams): made on first use, with its passes and weld. */
  private texturedNormals: NormalCage | null = null;
  private texturedNormalPasses: GpuSubdivision | null = null;
  private shadedTexturedOutput: TexturedOutput | null = null;
  /** Whether the textured output of the last encode has its normals split (`shadedTexturedOutput`). */
  private texturedShaded = false;
  private uploadedTexturedNormals: { destroy(): void } | null = null;
  private normals: NormalCage | null = null;
  /** The normal cage's passes (the mesh's plan over the normal cage's layout): made on first use. */
  private normalPasses: GpuSubdivision | null = null;
  private shadedOutput: TexturedOutput | null = null;
  /** Whether the last encode's hard-edged output is current, and where (the mesh's own buffers when nothing splits). */
  private hardEdgesCurrent: 'welded' | 'mesh' | null = null;
  private uploadedNormals: { destroy(): void } | null = null;
  /** The adaptive frame's totals, for hardEdgeBuffers where it is the mesh's own. */
  private shadedCounts = { vertices: 0, triangles: 0 };
  private cagePositions: Float64Array;
  private readonly gpuOptions: Omit<GpuSubdivisionOptions, 'descent'>;

  constructor(
    readonly device: GPUDevice,
    readonly prepared: SurfacePlan,
    opts: GpuSurfaceOptions = {},
  ) {
    this.gpuOptions = opts.gpu ?? {};
    this.cagePositions = Float64Array.from(prepared.cage.positions);
    this.mesh = new GpuSubdivision(device, prepared.plan, prepared.plan.base, { ...opts.gpu, descent: prepared.descent });
    try {
      this.mesh.setCage(prepared.cage.positions);
      if (opts.displacement) this.setDisplacement(opts.displacement);
    } catch (e) {
      this.destroy();
      throw e;
    }
  }

  /** Whether the surface has a UV channel (the cage's vt, unless planSurface left it out). */
  get hasUVs(): boolean {
    return this.prepared.uv !== null;
  }

  /**
   * The UV cage's passes (its output vertices are the UVs, x and y), or null without UVs. Made
   * on first use (a UV pass, a displacement): adaptive UVs come from the CPU and need none.
   */
  get uv(): GpuSubdivision | null {
    const u = this.prepared.uv;
    if (!u || this.uvPasses) return this.uvPasses;
    this.uvPasses = new GpuSubdivision(this.device, u.plan, u.plan.base, { descent: u.descent });
    this.uvPasses.setCage(u.uv.cage.positions);
    return this.uvPasses;
  }

  get plan(): Plan {
    return this.prepared.plan;
  }

  get cage(): Cage {
    return this.prepared.cage;
  }

  get uvPlan(): UVPlan | null {
    return this.prepared.uv;
  }

  get nonQuads(): boolean {
    return this.prepared.nonQuads;
  }

  /** The GpuDisplacement, or null without a map. */
  get displacement(): GpuDisplacement | null {
    return this.disp;
  }

  /** Sets (or with null removes) the displacement map; the old GpuDisplacement is freed. Needs UVs. */
  setDisplacement(d: SurfaceDisplacement | null): GpuDisplacement | null {
    this.disp?.destroy();
    this.disp = null;
    for (const d of this.normalDisps.values()) d.destroy();
    this.normalDisps.clear();
    this.dispSource = null;
    if (d === null) return null;
    if (!this.hasUVs)
      throw new CcError('option', 'displacement needs texture coordinates (vt with per-corner indices), and this surface has none');
    const { map, ...opts } = d;
    this.disp = new GpuDisplacement(this.device, this.mesh, this.uv!, map, opts);
    this.dispSource = d;
    return this.disp;
  }

  /**
   * The normal cage's passes' displacement (hard edges on a displaced surface): the same map,
   * options and current scale as the mesh's, so each split vertex's normal is that of the
   * displaced surface seen from its own side's faces.
   */
  private normalDisplacement(passes: GpuSubdivision): GpuDisplacement {
    let d = this.normalDisps.get(passes);
    if (!d) {
      const { map, ...opts } = this.dispSource!;
      d = new GpuDisplacement(this.device, passes, this.uv!, map, opts);
      this.normalDisps.set(passes, d);
    }
    d.setScale(this.disp!.scale);
    return d;
  }

  /**
   * The displaced surface on the CPU as the GPU evaluates it (adaptive split normals of a
   * displaced frame): DisplacedEvaluator over the descent mirrors of the positions' and the UVs'
   * plans, with the short cut's limit tangents at irregular corners (the GPU's vector frame there).
   */
  private displacedEvaluator(): DisplacedEvaluator {
    const positions = new DescentEvaluator(this.plan, this.prepared.descent, this.cagePositions);
    positions.exactCornerDerivatives = false;
    const u = this.prepared.uv!;
    const uvEv = new DescentEvaluator(u.plan, u.descent, u.uv.cage.positions);
    uvEv.exactCornerDerivatives = false;
    const { map, maxAdaptiveVertices: _, ...opts } = this.dispSource!;
    return new DisplacedEvaluator(positions, uvSamples(uvEv), map, { ...opts, scale: this.disp!.scale });
  }

  /** New cage positions (animation): the next encode runs the subdivision pass again. The UVs stay. */
  setCage(positions: ArrayLike<number>): void {
    this.mesh.setCage(positions);
    this.normalPasses?.setCage(positions);
    this.texturedNormalPasses?.setCage(positions);
    this.cagePositions = Float64Array.from(positions);
  }

  /** The normal cage of the surface (tess/hardEdges.ts): where the hard-edged output splits the normals. */
  get normalCage(): NormalCage {
    this.normals ??= normalCage(this.plan.base);
    return this.normals;
  }

  /** The normal cage's passes (null where nothing splits): the mesh's plan and cage over the normal cage's layout. */
  private get hardEdgePasses(): GpuSubdivision | null {
    if (!this.normalCage.split) return null;
    if (!this.normalPasses) {
      this.normalPasses = new GpuSubdivision(this.device, this.plan, this.normalCage.level, {
        ...this.gpuOptions,
        descent: this.prepared.descent,
      });
      this.normalPasses.setCage(this.cagePositions);
    }
    return this.normalPasses;
  }

  /** The textured normal cage (hard edges and UV seams split): the vertex set of the textured hard-edged output. */
  get texturedNormalCage(): NormalCage | null {
    if (!this.prepared.uv) return null;
    this.texturedNormals ??= normalCage(this.plan.base, this.prepared.uv.plan.base);
    return this.texturedNormals;
  }

  /** The textured normal cage's passes (the mesh's plan and cage over its layout): made on first use. */
  private get texturedHardEdgePasses(): GpuSubdivision {
    if (!this.texturedNormalPasses) {
      this.texturedNormalPasses = new GpuSubdivision(this.device, this.plan, this.texturedNormalCage!.level, {
        ...this.gpuOptions,
        descent: this.prepared.descent,
      });
      this.texturedNormalPasses.setCage(this.cagePositions);
    }
    return this.texturedNormalPasses;
  }

  private shadedTextured(): TexturedOutput {
    if (!this.shadedTexturedOutput) {
      const limits = this.device.limits;
      this.shadedTexturedOutput = new TexturedOutput(
        new GpuResources(this.device, Math.min(limits.maxStorageBufferBindingSize, limits.maxBufferSize)),
        'texturedHardEdges',
      );
    }
    return this.shadedTexturedOutput;
  }

  private shaded(): TexturedOutput {
    if (!this.shadedOutput) {
      const limits = this.device.limits;
      this.shadedOutput = new TexturedOutput(
        new GpuResources(this.device, Math.min(limits.maxStorageBufferBindingSize, limits.maxBufferSize)),
        'hardEdges',
      );
    }
    return this.shadedOutput;
  }

  /** K as the surface takes it: rounded up to even where the cage has triangles or n-gons. */
  evenSegments(K: number): number {
    return this.nonQuads && K % 2 ? K + 1 : K;
  }

  /** The largest K ≤ `K` whose uniform output fits (GpuSubdivision.fittingSegments). */
  fittingSegments(K: number): number {
    return this.mesh.fittingSegments(K);
  }

  outputSize(K: number): { vertices: number; triangles: number } {
    return this.mesh.outputSize(K);
  }

  /** Uniform tessellation at K: the mesh's passes, then the UV cage's at the K used, then the displacement. */
  encode(encoder: GPUCommandEncoder, settings: SurfaceTessellationSettings): EncodedSurface {
    const { uvs, displace, textured, hardEdges, ...rest } = settings;
    const weld = textured ? this.textured() : null; // refuses before anything is recorded
    const r = this.mesh.encode(encoder, rest);
    const disp = displace !== false ? this.disp : null;
    let uvMatch = false;
    let uvVertices = 0;
    if (this.hasUVs && (uvs !== false || disp || textured) && r.segments > 0) {
      const u = this.uv!.encode(encoder, { segments: r.segments });
      uvMatch = u.segments === r.segments;
      uvVertices = u.vertices;
    }
    if (disp && uvMatch) disp.encode(encoder);
    let welded = weld !== null && uvMatch;
    this.texturedShaded = false;
    if (welded) {
      const m = this.mesh.buffers;
      const u = this.uv!.buffers;
      const source = {
        meshVertices: m.vertices,
        meshIndices: m.indices,
        meshVertexCount: r.vertices,
        uvs: u.vertices,
        uvIndices: u.indices,
        uvStride: 6,
        uvVertexCount: uvVertices,
        triangles: r.triangles,
      };
      if (hardEdges && this.normalCage.split) {
        // Split normals in the textured output: the textured normal cage's passes at the same K, then the three-source weld.
        const passes = this.texturedHardEdgePasses;
        const n = passes.encode(encoder, { segments: r.segments });
        welded = n.segments === r.segments;
        if (welded) {
          if (disp) this.normalDisplacement(passes).encode(encoder);
          const b = passes.buffers;
          this.shadedTextured().encode(encoder, {
            ...source,
            normals: { vertices: b.vertices, indices: b.indices, vertexCount: n.vertices },
          });
          this.texturedShaded = true;
        }
      } else weld!.encode(encoder, source);
    }
    this.texturedCurrent = welded;
    this.hardEdgesCurrent = null;
    if (hardEdges && r.segments > 0) {
      const passes = this.hardEdgePasses;
      if (!passes) this.hardEdgesCurrent = 'mesh';
      else {
        const n = passes.encode(encoder, { segments: r.segments });
        if (n.segments === r.segments) {
          // Displaced: the normal cage's output displaced too (its normals; the positions are the mesh's).
          if (disp && uvMatch) this.normalDisplacement(passes).encode(encoder);
          const m = this.mesh.buffers;
          this.shaded().encode(encoder, {
            meshVertices: m.vertices,
            meshIndices: m.indices,
            meshVertexCount: r.vertices,
            uvs: passes.buffers.vertices,
            uvIndices: passes.buffers.indices,
            uvStride: 6,
            uvVertexCount: n.vertices,
            triangles: r.triangles,
          });
          this.hardEdgesCurrent = 'welded';
        }
      }
    }
    const encoded = {
      ...r,
      uvs: uvMatch,
      displaced: disp !== null && uvMatch,
      textured: welded,
      hardEdges: this.hardEdgesCurrent !== null,
    };
    this.last = { mode: 'uniform', encoded };
    return encoded;
  }

  /** Adaptive tessellation from a camera: GpuDisplacement's pass where a map is set (factors and culling on the displaced surface). */
  encodeAdaptive(
    encoder: GPUCommandEncoder,
    settings: AdaptiveTessellationSettings,
    opts: { displace?: boolean } = {},
  ): { displaced: boolean } {
    const disp = opts.displace !== false ? this.disp : null;
    if (disp) disp.encodeAdaptive(encoder, settings);
    else this.mesh.encodeAdaptive(encoder, settings);
    this.texturedCurrent = false;
    this.hardEdgesCurrent = null;
    this.last = { mode: 'adaptive', displaced: disp !== null };
    return { displaced: disp !== null };
  }

  /** The last uniform encode's result (null before one, or after an adaptive encode). */
  get encoded(): EncodedSurface | null {
    return this.last?.mode === 'uniform' ? this.last.encoded : null;
  }

  /** Resolves once the device accepted every buffer; throws the `gpu` CcError of a refused one. */
  async ready(): Promise<void> {
    await this.mesh.ready();
    await this.uvPasses?.ready();
    await this.disp?.ready();
    for (const d of this.normalDisps.values()) await d.ready();
    await this.texturedOutput?.ready();
    await this.normalPasses?.ready();
    await this.shadedOutput?.ready();
    await this.texturedNormalPasses?.ready();
    await this.shadedTexturedOutput?.ready();
  }

  /** The GPU's totals of the last tessellation (vertices, triangles, overflow). */
  readStats(): Promise<{ vertices: number; triangles: number; overflow: boolean }> {
    return this.mesh.readStats();
  }

  /**
   * The last encode's output, read back (after its submit). An adaptive output past the budget
   * is a `limit` CcError (`hint` says what to change: a CLI option, a setting).
   */
  async readTessellation(hint = 'raise the target error (errorPx)'): Promise<Tessellation> {
    await this.disp?.ready(); // a scratch buffer the device refused is a gpu error here, not garbage
    if (this.last?.mode === 'adaptive') {
      const stats = await this.mesh.readStats();
      if (stats.overflow) {
        throw new CcError(
          'limit',
          `the adaptive tessellation (${stats.triangles} triangles, ${stats.vertices} vertices) does not fit the triangle budget${this.last.displaced ? " or the displacement's vertex capacity" : ''}; ${hint}`,
        );
      }
    }
    return this.mesh.readTessellation();
  }

  /**
   * The UVs of the last encode, triangle for triangle the mesh's: uniform, the UV pass's output
   * (null when it did not run at the mesh's K); adaptive, the CPU's UV tessellation for the
   * GPU's factors (the CPU mirror is index for index the GPU's tessellation). Null without UVs.
   */
  async readUVs(): Promise<UVTessellation | null> {
    if (!this.prepared.uv || !this.last) return null;
    if (this.last.mode === 'uniform') {
      if (!this.last.encoded.uvs) return null;
      const t = await this.uv!.readTessellation();
      return {
        uvs: Float64Array.from({ length: (t.positions.length / 3) * 2 }, (_, i) => t.positions[3 * (i >> 1) + (i & 1)]!),
        uvTriangles: t.triangles,
      };
    }
    const u = this.prepared.uv;
    this.uvEvaluator ??= new LimitEvaluator(u.plan, u.uv.cage.positions);
    return tessellateUVAdaptive(u.plan, u.plan.base, this.uvEvaluator, this.plan.base, await this.mesh.readFactors());
  }

  /**
   * The normals of the last encode split along hard edges, triangle for triangle the mesh's:
   * uniform, the normal cage's passes (null unless the encode asked for `hardEdges`); adaptive,
   * the CPU's normal tessellation for the GPU's factors (tess/hardEdges.ts, as readUVs). Null
   * where nothing splits (the mesh's own normals are the split ones). Displaced adaptive: the
   * displaced surface's, from DisplacedEvaluator over the GPU's plan mirrors (displacedEvaluator).
   */
  async readNormals(): Promise<NormalTessellation | null> {
    if (!this.last || !this.normalCage.split) return null;
    if (this.last.mode === 'uniform') {
      if (this.hardEdgesCurrent !== 'welded') return null;
      const t = await this.normalPasses!.readTessellation();
      return { normals: t.normals, normalTriangles: t.triangles };
    }
    // Displaced: each side's normal of the displaced surface, from its own faces (the GPU's displaced field, on the CPU).
    const evaluator = this.last.displaced ? this.displacedEvaluator() : new LimitEvaluator(this.plan, this.cagePositions);
    return tessellateNormalsAdaptive(this.plan, this.normalCage, evaluator, await this.mesh.readFactors());
  }

  /**
   * The last encode's tessellation and UVs, as `writeObj` takes them (see readTessellation,
   * readUVs), and with `{ hardEdges: true }` its split normals (readNormals; adaptive on the CPU).
   */
  async read(
    hint?: string,
    opts: { hardEdges?: boolean } = {},
  ): Promise<{ mesh: Tessellation; uvs: UVTessellation | null; normals: NormalTessellation | null }> {
    const mesh = await this.readTessellation(hint);
    const uvs = await this.readUVs();
    if (uvs && uvs.uvTriangles.length !== mesh.triangles.length)
      throw new Error(`UV tessellation has ${uvs.uvTriangles.length / 3} triangles, the surface ${mesh.triangles.length / 3}`);
    const normals = opts.hardEdges ? await this.readNormals() : null;
    if (normals && normals.normalTriangles.length !== mesh.triangles.length)
      throw new Error(`split normals have ${normals.normalTriangles.length / 3} triangles, the surface ${mesh.triangles.length / 3}`);
    return { mesh, uvs, normals };
  }

  /**
   * The bounds of the limit surface (displaced where a map is set) from a uniform tessellation
   * at K (2 by default, as the CLI and the viewer frame), read back; the cage's where nothing
   * fits. Leaves that tessellation encoded (with the UV pass where `uvs`, and always where
   * a map displaces it; with the triangles' codes where `triangleInfo`, for a picture drawn from it).
   */
  async measureBounds(segments = 2, opts: { uvs?: boolean; triangleInfo?: boolean } = {}): Promise<Box> {
    const enc = this.device.createCommandEncoder({ label: 'ccsubdiv bounds' });
    this.encode(enc, { segments, uvs: opts.uvs ?? false, triangleInfo: opts.triangleInfo ?? false });
    this.device.queue.submit([enc.finish()]);
    const t = await this.readTessellation();
    this.box = t.positions.length ? bounds(t.positions) : bounds(this.cage.positions);
    return this.box;
  }

  /** The last measured bounds (measureBounds), else the cage's. */
  get bounds(): Box {
    return this.box ?? bounds(this.cage.positions);
  }

  /** A view of the surface: the camera framing `bounds` (fields of `camera` override), and the adaptive settings at `errorPx`. */
  view(width: number, height: number, opts: { camera?: Partial<Camera>; errorPx?: number } = {}): FramedView {
    const b = this.bounds;
    const camera = frameCamera(b.min, b.max, width, height, opts.camera ?? {});
    const vp = viewProjection(camera, width, height);
    return {
      camera,
      viewProjection: vp,
      width,
      height,
      settings: { viewProjection: vp, eye: camera.eye, width, height, ...(opts.errorPx !== undefined ? { errorPx: opts.errorPx } : {}) },
    };
  }

  /** The renderer's buffers for the last encode: the mesh's, with the UV pass's where it ran at the mesh's K. */
  get buffers(): SurfaceBuffers {
    const e = this.encoded;
    if (e?.uvs && this.uvPasses)
      return { ...this.mesh.buffers, uvs: this.uvPasses.buffers.vertices, uvIndices: this.uvPasses.buffers.indices, uvStride: 6 };
    return this.mesh.buffers;
  }

  /**
   * The renderer's buffers with UVs for the last encode, adaptive too (the CPU's UVs for the
   * GPU's factors, uploaded; freed by the next call or destroy). Without UVs: the mesh's.
   */
  async renderBuffers(): Promise<SurfaceBuffers> {
    if (this.last?.mode !== 'adaptive' || !this.hasUVs) return this.buffers;
    const t = await this.readUVs();
    this.uploaded?.destroy();
    this.uploaded = t ? uploadUVs(this.device, t.uvs, t.uvTriangles) : null;
    if (!this.uploaded) return this.mesh.buffers;
    return { ...this.mesh.buffers, uvs: this.uploaded.uvs, uvIndices: this.uploaded.uvIndices, uvStride: this.uploaded.uvStride };
  }

  private textured(): TexturedOutput {
    if (!this.texturedOutput) {
      if (!this.prepared.uv) throw new CcError('option', 'a textured output needs a surface with UVs (vt with per-corner indices)');
      const weldable = uvWeldable(this.prepared.plan.base, this.prepared.uv!.plan.base);
      if (!weldable.ok) {
        throw new CcError(
          'option',
          `no textured output for this surface: ${weldable.reason}; draw \`buffers\` with its UV index stream (uvs, uvIndices) instead`,
        );
      }
      const limits = this.device.limits;
      this.texturedOutput = new TexturedOutput(
        new GpuResources(this.device, Math.min(limits.maxStorageBufferBindingSize, limits.maxBufferSize)),
      );
    }
    return this.texturedOutput;
  }

  /**
   * The textured output of the last encode — one vertex per UV vertex (position float32x3 at 0,
   * normal float32x3 at 12, uv float32x2 at 24; stride 32), welded where the UVs agree and split
   * along seams (bit-identical positions), uint32 indices drawn by the mesh's
   * `buffers.drawArgs` — or null: the last encode was not `textured` (uniform) and
   * `weldAdaptiveUVs` did not follow it (adaptive), or the surface has no UVs.
   */
  get texturedBuffers(): TexturedBuffers | null {
    const out = this.texturedShaded ? this.shadedTexturedOutput : this.texturedOutput;
    return this.texturedCurrent && out ? out.buffers : null;
  }

  /**
   * The textured output of the last adaptive frame (after its submit): the UVs are the CPU's UV
   * tessellation for the GPU's factors (readUVs: the factors and totals are read back, not the
   * vertices), uploaded and welded with the mesh's output on the GPU. Null without UVs. With
   * `{ hardEdges: true }`, its normals split along hard edges (displaced ones too): the CPU's
   * textured-normal-cage normals for the GPU's factors, uploaded, and the three-source weld.
   */
  async weldAdaptiveUVs(opts: { hardEdges?: boolean } = {}): Promise<TexturedBuffers | null> {
    if (this.last?.mode !== 'adaptive' || !this.hasUVs) return null;
    const weld = this.textured(); // refuses a surface whose UVs cannot be welded, before any work
    const [uv, stats] = await Promise.all([this.readUVs(), this.mesh.readStats()]);
    if (!uv) return null;
    const split = opts.hardEdges === true && this.normalCage.split;
    this.uploaded?.destroy();
    this.uploaded = uploadUVs(this.device, uv.uvs, uv.uvTriangles);
    const encoder = this.device.createCommandEncoder({ label: 'ccsubdiv weld adaptive UVs' });
    const m = this.mesh.buffers;
    const triangles = uv.uvTriangles.length / 3;
    if (stats.overflow || triangles !== stats.triangles)
      throw new Error(`adaptive UVs: ${triangles} triangles, the GPU's frame ${stats.triangles}${stats.overflow ? ' (over budget)' : ''}`);
    const source = {
      meshVertices: m.vertices,
      meshIndices: m.indices,
      meshVertexCount: stats.vertices,
      uvs: this.uploaded.uvs,
      uvIndices: this.uploaded.uvIndices,
      uvStride: this.uploaded.uvStride,
      uvVertexCount: uv.uvs.length / 2,
      triangles,
    };
    this.uploadedTexturedNormals?.destroy();
    this.uploadedTexturedNormals = null;
    if (split) {
      const evaluator = this.last.displaced ? this.displacedEvaluator() : new LimitEvaluator(this.plan, this.cagePositions);
      const n = tessellateNormalsAdaptive(this.plan, this.texturedNormalCage!, evaluator, await this.mesh.readFactors());
      if (n.normalTriangles.length !== 3 * triangles)
        throw new Error(`adaptive split normals: ${n.normalTriangles.length / 3} triangles, the GPU's frame ${triangles}`);
      const up = uploadNormals(this.device, n);
      this.uploadedTexturedNormals = up;
      this.shadedTextured().encode(encoder, { ...source, normals: up });
    } else weld.encode(encoder, source);
    this.device.queue.submit([encoder.finish()]);
    this.texturedCurrent = true;
    this.texturedShaded = split;
    return (split ? this.shadedTexturedOutput! : this.texturedOutput!).buffers;
  }

  /**
   * The hard-edged output of the last uniform encode with `hardEdges` (or of weldAdaptiveNormals) — one vertex per
   * (position, normal side): position float32x3 at 0, normal float32x3 at 12, stride 24; the
   * normal split along infinitely sharp creases and at corners, positions bit-identical copies
   * of the mesh's; uint32 indices drawn by the mesh's `buffers.drawArgs` — or null. Where the
   * surface has no hard edge it is the mesh's own output buffers (`buffers`). After an adaptive
   * frame: what `weldAdaptiveNormals` made.
   */
  get hardEdgeBuffers(): TexturedBuffers | null {
    if (this.hardEdgesCurrent === null) return null;
    if (this.hardEdgesCurrent === 'mesh') {
      const m = this.mesh.buffers;
      const e = this.encoded;
      return {
        vertices: m.vertices,
        indices: m.indices,
        vertexCount: e?.vertices ?? this.shadedCounts.vertices,
        triangleCount: e?.triangles ?? this.shadedCounts.triangles,
        version: this.mesh.outputVersion,
      };
    }
    return this.shadedOutput!.buffers;
  }

  /**
   * The hard-edged output of the last adaptive frame (after its submit): the split normals are
   * the CPU's for the GPU's factors (readNormals: the factors and totals are read back, not the
   * vertices), uploaded and welded with the mesh's output on the GPU, as weldAdaptiveUVs. The
   * mesh's own buffers where nothing splits; null before an adaptive frame.
   */
  async weldAdaptiveNormals(): Promise<TexturedBuffers | null> {
    if (this.last?.mode !== 'adaptive') return null;
    const stats = await this.mesh.readStats();
    if (stats.overflow) throw new Error(`adaptive normals: the GPU's frame is over budget (${stats.triangles} triangles)`);
    if (!this.normalCage.split) {
      this.hardEdgesCurrent = 'mesh';
      this.shadedCounts = { vertices: stats.vertices, triangles: stats.triangles };
      const m = this.mesh.buffers;
      return {
        vertices: m.vertices,
        indices: m.indices,
        vertexCount: stats.vertices,
        triangleCount: stats.triangles,
        version: this.mesh.outputVersion,
      };
    }
    const n = (await this.readNormals())!;
    const triangles = n.normalTriangles.length / 3;
    if (triangles !== stats.triangles) throw new Error(`adaptive normals: ${triangles} triangles, the GPU's frame ${stats.triangles}`);
    this.uploadedNormals?.destroy();
    const { vertices, indices, vertexCount: count } = uploadNormals(this.device, n);
    this.uploadedNormals = {
      destroy() {
        vertices.destroy();
        indices.destroy();
      },
    };
    const encoder = this.device.createCommandEncoder({ label: 'ccsubdiv weld adaptive normals' });
    const m = this.mesh.buffers;
    this.shaded().encode(encoder, {
      meshVertices: m.vertices,
      meshIndices: m.indices,
      meshVertexCount: stats.vertices,
      uvs: vertices,
      uvIndices: indices,
      uvStride: 6,
      uvVertexCount: count,
      triangles,
    });
    this.device.queue.submit([encoder.finish()]);
    this.hardEdgesCurrent = 'welded';
    return this.shadedOutput!.buffers;
  }

  /** The hard-edged output, read back (after the submit of its encode): weldNormals's arrays. Null when there is none. */
  async readHardEdges(): Promise<{ vertices: Float32Array; indices: Uint32Array } | null> {
    if (this.hardEdgesCurrent === 'welded') {
      await this.shadedOutput!.ready();
      return this.shadedOutput!.read();
    }
    if (this.hardEdgesCurrent === 'mesh') {
      const t = await this.mesh.readTessellation();
      const vertices = new Float32Array(2 * t.positions.length);
      for (let i = 0; i < t.positions.length / 3; i++) {
        for (let k = 0; k < 3; k++) {
          vertices[6 * i + k] = t.positions[3 * i + k]!;
          vertices[6 * i + 3 + k] = t.normals[3 * i + k]!;
        }
      }
      return { vertices, indices: t.triangles };
    }
    return null;
  }

  /** The textured output, read back (after the submit of its encode): weldUVs's arrays. Null when there is none. */
  async readTextured(): Promise<{ vertices: Float32Array; indices: Uint32Array } | null> {
    if (!this.texturedBuffers) return null;
    const out = this.texturedShaded ? this.shadedTexturedOutput! : this.texturedOutput!;
    await out.ready();
    return out.read();
  }

  /** Frees every GPU buffer (the SurfacePlan stays usable for another GpuSurface). */
  destroy(): void {
    this.texturedOutput?.destroy();
    this.texturedOutput = null;
    this.texturedCurrent = false;
    this.shadedTexturedOutput?.destroy();
    this.shadedTexturedOutput = null;
    this.texturedShaded = false;
    this.texturedNormalPasses?.destroy();
    this.texturedNormalPasses = null;
    this.uploadedTexturedNormals?.destroy();
    this.uploadedTexturedNormals = null;
    this.shadedOutput?.destroy();
    this.shadedOutput = null;
    this.normalPasses?.destroy();
    this.normalPasses = null;
    this.hardEdgesCurrent = null;
    this.uploadedNormals?.destroy();
    this.uploadedNormals = null;
    this.disp?.destroy();
    this.disp = null;
    for (const d of this.normalDisps.values()) d.destroy();
    this.normalDisps.clear();
    this.uploaded?.destroy();
    this.uploaded = null;
    this.uvPasses?.destroy();
    this.uvPasses = null;
    this.mesh.destroy();
  }
}

/**
 * Split normals uploaded as the normal cage's passes write them (6 floats per vertex, the
 * normal at 3) with their index stream: a weld's `normals` source, freed by `destroy`.
 */
function uploadNormals(
  device: GPUDevice,
  n: NormalTessellation,
): { vertices: GPUBuffer; indices: GPUBuffer; vertexCount: number; destroy(): void } {
  const count = n.normals.length / 3;
  const records = new Float32Array(6 * Math.max(1, count));
  for (let i = 0; i < count; i++) for (let k = 0; k < 3; k++) records[6 * i + 3 + k] = n.normals[3 * i + k]!;
  const vertices = bufferWithData(device, 'ccsubdiv adaptive split normals', records, GPUBufferUsage.STORAGE);
  const indices = bufferWithData(
    device,
    'ccsubdiv adaptive normal indices',
    n.normalTriangles.length ? n.normalTriangles : new Uint32Array(3),
    GPUBufferUsage.STORAGE,
  );
  return {
    vertices,
    indices,
    vertexCount: count,
    destroy() {
      vertices.destroy();
      indices.destroy();
    },
  };
}
