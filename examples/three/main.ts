/**
 * ccsubdiv in three.js (WebGPURenderer, the `three` npm package): three and ccsubdiv share one
 * GPUDevice; the GPU output buffers become the buffers of a three BufferGeometry — an
 * interleaved position/normal attribute, a uint32 index and an indirect draw — so three draws
 * the subdivision surface with drawIndexedIndirect and no vertex ever comes back to the CPU.
 *
 * three has no public call to wrap a GPUBuffer it did not create. It creates an attribute's
 * buffer the first time it sees the attribute, unless the backend already holds one for it
 * (`renderer.backend.get(attribute).buffer`, WebGPUAttributeUtils.createAttribute): so we hand it
 * ours before the first render, and again whenever ccsubdiv reallocates (outputVersion).
 */
import { GpuSubdivision, buildPlan, buildTopology } from 'ccsubdiv';
import {
  BufferAttribute,
  BufferGeometry,
  Color,
  DirectionalLight,
  HemisphereLight,
  InterleavedBuffer,
  InterleavedBufferAttribute,
  Mesh,
  MeshLambertMaterial,
  PerspectiveCamera,
  Scene,
} from 'three';
import { IndirectStorageBufferAttribute, WebGPURenderer } from 'three/webgpu';
import { SEGMENTS, cage, cameraMatrix, deform, loop } from '../common.js';

const adapter = await navigator.gpu?.requestAdapter();
if (!adapter) throw new Error('WebGPU is not available in this browser');
const device = await adapter.requestDevice();

const canvas = document.querySelector('canvas')!;
const renderer = new WebGPURenderer({ canvas, device, antialias: true });
renderer.setSize(innerWidth, innerHeight, false);
await renderer.init();

const subdivision = new GpuSubdivision(device, buildPlan(cage), buildTopology(cage).level);

// Stand-in CPU arrays (never uploaded: three gets ccsubdiv's GPU buffers instead). The
// interleaved buffer gives three the layout: 6 floats per vertex, position at 0, normal at 3.
const vertexData = new InterleavedBuffer(new Float32Array(6), 6);
const geometry = new BufferGeometry();
geometry.setAttribute('position', new InterleavedBufferAttribute(vertexData, 3, 0));
geometry.setAttribute('normal', new InterleavedBufferAttribute(vertexData, 3, 3));
const index = new BufferAttribute(new Uint32Array(3), 1);
geometry.setIndex(index);
// The GPU writes drawIndexedIndirect's 5 words at buffers.indexedDrawArgsOffset.
const indirect = new IndirectStorageBufferAttribute(new Uint32Array(5), 1);
geometry.setIndirect(indirect, subdivision.buffers.indexedDrawArgsOffset);

const mesh = new Mesh(geometry, new MeshLambertMaterial({ color: 0x3a78c8 }));
mesh.frustumCulled = false; // three's bounds would come from the stand-in arrays

const scene = new Scene();
scene.background = new Color(0xffffff);
scene.add(mesh, new HemisphereLight(0xffffff, 0x404050, 1.5));
const sun = new DirectionalLight(0xffffff, 2);
sun.position.set(0.3, 1, 0.6);
scene.add(sun);

// The library's camera matrix, so that every example draws the same view (an ordinary
// PerspectiveCamera with position / lookAt works just as well).
const camera = new PerspectiveCamera();
camera.matrixAutoUpdate = false;
// Before the matrix: three recomputes the projection of a camera whose coordinate system (depth
// range) is not the renderer's.
camera.coordinateSystem = renderer.coordinateSystem;
camera.projectionMatrix.fromArray(cameraMatrix(innerWidth, innerHeight));
camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();

const backend = (renderer as unknown as { backend: { get(o: object): { buffer?: GPUBuffer } } }).backend;
let wrapped = -1;
/** Hands ccsubdiv's current buffers to three (first frame, and after a reallocation). */
function shareBuffers(): void {
  if (wrapped === subdivision.outputVersion) return;
  const { vertices, indices, drawArgs } = subdivision.buffers;
  backend.get(vertexData).buffer = vertices;
  backend.get(index).buffer = indices;
  backend.get(indirect).buffer = drawArgs;
  wrapped = subdivision.outputVersion;
}

const positions = new Float32Array(cage.positions.length);
async function frame(t: number): Promise<void> {
  subdivision.setCage(deform(t, positions));
  const encoder = device.createCommandEncoder();
  subdivision.encode(encoder, { segments: SEGMENTS });
  device.queue.submit([encoder.finish()]);
  shareBuffers();
  renderer.render(scene, camera);
  await device.queue.onSubmittedWorkDone();
}

void device.lost.then((info) => console.error(`WebGPU device lost (${info.reason}): ${info.message}; reload to start again`));
loop(frame, 'three');
