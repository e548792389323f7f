/**
 * ccsubdiv in Babylon.js (WebGPUEngine, `@babylonjs/core`): ccsubdiv runs on the engine's own
 * GPUDevice, and its output buffers become the mesh's vertex buffers (interleaved position and
 * normal), index buffer and GPU-written indirect draw — no vertex ever comes back to the CPU.
 *
 * Babylon wraps a GPUBuffer it did not create with WebGPUDataBuffer, and
 * SubMesh.setIndirectDrawBuffer draws from GPU-written arguments. Its engine has no public way
 * to be given a device, nor to hand out its own: `engine._device` is the one field there is.
 */
import { VertexBuffer } from '@babylonjs/core/Buffers/buffer.js';
import { FreeCamera } from '@babylonjs/core/Cameras/freeCamera.js';
import { WebGPUEngine } from '@babylonjs/core/Engines/webgpuEngine.js';
import { HemisphericLight } from '@babylonjs/core/Lights/hemisphericLight.js';
import { StandardMaterial } from '@babylonjs/core/Materials/standardMaterial.js';
import { Color3, Color4 } from '@babylonjs/core/Maths/math.color.js';
import { Matrix, Vector3 } from '@babylonjs/core/Maths/math.vector.js';
import { BoundingInfo } from '@babylonjs/core/Culling/boundingInfo.js';
import { Geometry } from '@babylonjs/core/Meshes/geometry.js';
import { Mesh } from '@babylonjs/core/Meshes/mesh.js';
import { WebGPUDataBuffer } from '@babylonjs/core/Meshes/WebGPU/webgpuDataBuffer.js';
import { Scene } from '@babylonjs/core/scene.js';
import { GpuSubdivision, buildPlan, buildTopology } from 'ccsubdiv';
import { SEGMENTS, cage, cameraMatrix, deform, loop } from '../common.js';

const canvas = document.querySelector('canvas')!;
canvas.width = innerWidth;
canvas.height = innerHeight;
const engine = new WebGPUEngine(canvas, { antialias: true, adaptToDeviceRatio: false });
await engine.initAsync();
const device = (engine as unknown as { _device: GPUDevice })._device;

const subdivision = new GpuSubdivision(device, buildPlan(cage), buildTopology(cage).level);

const scene = new Scene(engine);
scene.useRightHandedSystem = true; // ccsubdiv's cages are right-handed, counter-clockwise
scene.clearColor = new Color4(1, 1, 1, 1);
// The library's camera matrix (view and projection in one), so that every example draws the
// same view; an ordinary ArcRotateCamera works just as well.
const camera = new FreeCamera('camera', Vector3.Zero(), scene);
camera.setTarget(new Vector3(0, 0, -1)); // view = identity
camera.freezeProjectionMatrix(Matrix.FromArray(cameraMatrix(canvas.width, canvas.height)));
new HemisphericLight('sky', new Vector3(0.3, 1, 0.6), scene);

const material = new StandardMaterial('surface', scene);
material.diffuseColor = new Color3(0.23, 0.47, 0.78);
material.backFaceCulling = false;
const mesh = new Mesh('surface', scene);
mesh.material = material;
new Geometry('surface', scene, undefined, false, mesh);
mesh.alwaysSelectAsActiveMesh = true; // Babylon's bounds would come from CPU positions it never sees
mesh.setBoundingInfo(new BoundingInfo(new Vector3(-2, -1, -2), new Vector3(2, 1, 2)));

let wrapped = -1;
/** Hands ccsubdiv's current buffers to Babylon (first frame, and after a reallocation). */
function shareBuffers(triangles: number): void {
  const { vertices, indices, drawArgs, indexedDrawArgsOffset } = subdivision.buffers;
  if (wrapped !== subdivision.outputVersion) {
    const data = new WebGPUDataBuffer(vertices, vertices.size);
    // Strides and offsets in floats: 6 per vertex, position at 0, normal at 3.
    const attribute = (kind: string, offset: number) =>
      new VertexBuffer(engine, data, kind, {
        updatable: false,
        stride: 6,
        offset,
        size: 3,
        type: VertexBuffer.FLOAT,
        takeBufferOwnership: false,
      });
    mesh.setVerticesBuffer(attribute(VertexBuffer.PositionKind, 0), false, vertices.size / 24);
    mesh.setVerticesBuffer(attribute(VertexBuffer.NormalKind, 3), false, vertices.size / 24);
    mesh.setIndexBuffer(new WebGPUDataBuffer(indices, indices.size), vertices.size / 24, 3 * triangles, true);
    mesh.subMeshes[0]!.setIndirectDrawBuffer(new WebGPUDataBuffer(drawArgs, drawArgs.size), indexedDrawArgsOffset, camera.renderPassId);
    wrapped = subdivision.outputVersion;
  }
}

const positions = new Float32Array(cage.positions.length);
async function frame(t: number): Promise<void> {
  subdivision.setCage(deform(t, positions));
  const encoder = device.createCommandEncoder();
  const out = subdivision.encode(encoder, { segments: SEGMENTS });
  device.queue.submit([encoder.finish()]);
  shareBuffers(out.triangles);
  await scene.whenReadyAsync();
  // What engine.runRenderLoop does each frame: WebGPUEngine submits its work in endFrame.
  engine.beginFrame();
  scene.render();
  engine.endFrame();
  await device.queue.onSubmittedWorkDone();
}

void device.lost.then((info) => console.error(`WebGPU device lost (${info.reason}): ${info.message}; reload to start again`));
loop(frame, 'babylon');
