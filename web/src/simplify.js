// Mesh simplification by vertex clustering (Rossignac & Borrel, 1993): every vertex moves to the
// mean of the vertices in its cubic cell, and triangles that collapse are dropped. The robot's
// meshes are finer (250k triangles) than a dashboard needs, and a machine without a GPU draws
// them slowly; at a few millimetres the shape is unchanged to the eye.
import * as THREE from 'three';

// A simplified, indexed copy of `geometry` (positions in metres) with cells of `cellM` metres.
export function clusterVertices(geometry, cellM) {
  const pos = geometry.attributes.position.array;
  const n = pos.length / 3;
  const cells = new Map();
  const sums = [];
  const cellOf = new Uint32Array(n);
  for (let i = 0; i < n; i++) {
    const x = pos[3 * i], y = pos[3 * i + 1], z = pos[3 * i + 2];
    const key = `${Math.floor(x / cellM)},${Math.floor(y / cellM)},${Math.floor(z / cellM)}`;
    let c = cells.get(key);
    if (c === undefined) { c = sums.length / 4; cells.set(key, c); sums.push(0, 0, 0, 0); }
    sums[4 * c] += x; sums[4 * c + 1] += y; sums[4 * c + 2] += z; sums[4 * c + 3] += 1;
    cellOf[i] = c;
  }
  const vertices = new Float32Array((sums.length / 4) * 3);
  for (let c = 0; c < sums.length / 4; c++) {
    for (let k = 0; k < 3; k++) vertices[3 * c + k] = sums[4 * c + k] / sums[4 * c + 3];
  }
  // Non-indexed input: vertices 3t, 3t+1, 3t+2 are triangle t; keep those whose corners stay apart.
  const index = [];
  for (let t = 0; t < n / 3; t++) {
    const a = cellOf[3 * t], b = cellOf[3 * t + 1], c = cellOf[3 * t + 2];
    if (a !== b && b !== c && a !== c) index.push(a, b, c);
  }
  const out = new THREE.BufferGeometry();
  out.setAttribute('position', new THREE.BufferAttribute(vertices, 3));
  out.setIndex(index);
  out.computeVertexNormals();
  return out;
}
