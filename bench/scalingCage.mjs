// The scaling cage of bench/scaling.mjs and bench/planmem.mjs: a closed torus grid of about
// `target` quads with one quad in 16 split into two triangles (valence-3 and -5 vertices).
import { makeCage } from '../dist/mesh/cage.js';

export function torusCage(target) {
  const rows = Math.max(4, Math.round(Math.sqrt(target / 2)));
  const cols = Math.max(4, Math.round(target / rows));
  const p = [];
  for (let i = 0; i < rows; i++) {
    const a = (2 * Math.PI * i) / rows;
    for (let j = 0; j < cols; j++) {
      const b = (2 * Math.PI * j) / cols;
      p.push((3 + Math.cos(a)) * Math.cos(b), Math.sin(a), (3 + Math.cos(a)) * Math.sin(b));
    }
  }
  const faces = [];
  const at = (i, j) => (i % rows) * cols + (j % cols);
  for (let i = 0; i < rows; i++) {
    for (let j = 0; j < cols; j++) {
      const q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
      if ((i * 7 + j * 3) % 16 === 0) faces.push([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
      else faces.push(q);
    }
  }
  return makeCage(p, faces);
}
