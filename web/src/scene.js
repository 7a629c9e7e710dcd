// The 3-D view: the subject's skeleton (in its torso frame) and the robot from its URDF (in its base
// frame), both z-up as in SPEC.md. What is drawn is exactly the state the server sent; tests read it
// back through humanPoints() and robotLinkPositions().
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import URDFLoader from 'urdf-loader';
import { clusterVertices } from './simplify.js';

// Frames a second at most when WebGL is drawn by the CPU.
const SOFTWARE_FPS = 8;
// The robot's meshes are drawn simplified to this cell size [m] (simplify.js).
const MESH_CELL_M = 0.012;
// Where the subject is drawn, beside the robot: an offset of the torso frame's origin in the view.
const HUMAN_OFFSET_M = new THREE.Vector3(-1.4, 0, 1.0);
const BONES = [
  ['left_shoulder', 'right_shoulder'], ['torso', 'pelvis'],
  ['left_shoulder', 'left_elbow'], ['left_elbow', 'left_wrist'], ['left_wrist', 'left_hand'],
  ['right_shoulder', 'right_elbow'], ['right_elbow', 'right_wrist'], ['right_wrist', 'right_hand'],
];

// Whether WebGL is drawn by the CPU (SwiftShader, llvmpipe): no GPU.
function softwareRenderer() {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : '';
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(name);
}

export class SceneView {
  constructor(canvas) {
    // A software renderer (no GPU) draws a frame in tens of milliseconds of the page's time:
    // there, no multisampling (it doubles the cost) and at most SOFTWARE_FPS frames a second, so
    // the page stays responsive (states are still taken in as they come).
    const software = softwareRenderer();
    this.minFrameMs = software ? 1000 / SOFTWARE_FPS : 0;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !software, preserveDrawingBuffer: true });
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b1f24);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(2.6, -2.6, 2.0);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(-0.3, 0, 0.6);
    this.controls.update();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x333344, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(2, -1, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(6, 24, 0x445, 0x333);
    grid.rotation.x = Math.PI / 2;
    this.scene.add(grid);

    this.human = new THREE.Group();
    this.human.name = 'human';
    this.human.position.copy(HUMAN_OFFSET_M);
    this.scene.add(this.human);
    this.joints = new Map();
    this.bones = [];
    this.sensors = new Map();
    this.targets = new Map();
    this.objects = new Map();
    this.table = null;
    this.robotRoot = new THREE.Group();
    this.robotRoot.name = 'robot';
    this.scene.add(this.robotRoot);
    this.robot = null;
    this._resize();
    window.addEventListener('resize', () => this._resize());
    // Draw only when something changed (a new state, the camera moved): a page that idles costs
    // nothing, and a busy machine is not kept busier by redrawing the same picture.
    this.dirty = true;
    this.controls.addEventListener('change', () => { this.dirty = true; });
    let lastFrameMs = -Infinity;
    const loop = (nowMs) => {
      if (this.dirty && nowMs - lastFrameMs >= this.minFrameMs) {
        this.dirty = false;
        lastFrameMs = nowMs;
        this.renderer.render(this.scene, this.camera);
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  _resize() {
    const c = this.renderer.domElement;
    const w = c.clientWidth || 800, h = c.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  // Loads the robot from its URDF; meshes named in the URDF as package://.../X.DAE are drawn from
  // the shipped STL of the same name, and links without one are drawn without a mesh.
  loadRobot(urdfUrl, meshBase, meshNames) {
    const loader = new URDFLoader();
    const stl = new STLLoader();
    const material = new THREE.MeshStandardMaterial({ color: 0xb03030, metalness: 0.2, roughness: 0.6 });
    loader.loadMeshCb = (path, manager, _urdfMaterial, done) => {
      const name = path.split('/').pop().replace(/\.dae$/i, '');
      const file = meshNames.includes(name) ? name : (meshNames.includes(name + '_collision') ? name + '_collision' : null);
      if (!file) { done(new THREE.Group()); return; }
      stl.load(`${meshBase}/${file}.STL`, (geom) => done(new THREE.Mesh(clusterVertices(geom, MESH_CELL_M), material)), undefined, () => done(new THREE.Group()));
    };
    return new Promise((resolve, reject) => {
      loader.load(urdfUrl, (robot) => {
        this.robot = robot;
        this.robotRoot.add(robot);
        this.dirty = true;
        resolve(robot);
      }, undefined, reject);
    });
  }

  _joint(name) {
    let m = this.joints.get(name);
    if (!m) {
      m = new THREE.Mesh(new THREE.SphereGeometry(0.025, 12, 8), new THREE.MeshStandardMaterial({ color: 0xe0e0e0 }));
      m.name = name;
      this.human.add(m);
      this.joints.set(name, m);
    }
    return m;
  }

  _bone(i) {
    if (!this.bones[i]) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(6), 3));
      this.bones[i] = new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x66bbff }));
      this.human.add(this.bones[i]);
    }
    return this.bones[i];
  }

  // state.human.points_torso_m: named points in the torso frame [m]; sensors: {name, p_m, q}.
  update(state) {
    this.dirty = true;
    const pts = (state.human && state.human.points_torso_m) || {};
    for (const [name, p] of Object.entries(pts)) this._joint(name).position.set(p[0], p[1], p[2]);
    BONES.forEach(([a, b], i) => {
      if (!pts[a] || !pts[b]) return;
      const attr = this._bone(i).geometry.attributes.position;
      attr.setXYZ(0, ...pts[a]); attr.setXYZ(1, ...pts[b]); attr.needsUpdate = true;
    });
    for (const s of (state.human && state.human.sensors) || []) {
      let box = this.sensors.get(s.name);
      if (!box) {
        box = new THREE.Mesh(new THREE.BoxGeometry(0.05, 0.035, 0.015), new THREE.MeshStandardMaterial({ color: 0xffaa22 }));
        box.name = `sensor:${s.name}`;
        this.human.add(box);
        this.sensors.set(s.name, box);
      }
      box.position.set(...s.p_m);
      box.quaternion.set(s.q[1], s.q[2], s.q[3], s.q[0]); // [w,x,y,z] -> three's (x,y,z,w)
    }
    const robot = state.robot || {};
    if (this.robot && robot.joints) {
      for (const [name, v] of Object.entries(robot.joints)) {
        if (this.robot.joints[name]) this.robot.joints[name].setJointValue(v);
      }
    }
    for (const [side, p] of Object.entries(robot.targets || {})) {
      let m = this.targets.get(side);
      if (!m) {
        m = new THREE.Mesh(new THREE.SphereGeometry(0.03, 12, 8), new THREE.MeshStandardMaterial({ color: 0x33ff66, transparent: true, opacity: 0.7 }));
        m.name = `target:${side}`;
        this.robotRoot.add(m);
        this.targets.set(side, m);
      }
      m.position.set(...p);
    }
    if (robot.table && !this.table) this._addTable(robot.table);
    for (const o of robot.objects || []) this._object(o).position.set(...o.p_m);
  }

  // The robot world's table: a box whose top is at top_z_m (base frame).
  _addTable(t) {
    const [hx, hy] = t.half_xy_m;
    this.table = new THREE.Mesh(new THREE.BoxGeometry(2 * hx, 2 * hy, t.thickness_m),
      new THREE.MeshStandardMaterial({ color: 0x8c6640, roughness: 0.8 }));
    this.table.name = 'table';
    this.table.position.set(t.centre_xy_m[0], t.centre_xy_m[1], t.top_z_m - t.thickness_m / 2);
    this.robotRoot.add(this.table);
  }

  // An object of the robot world, made when first seen: a sphere or an upright cylinder.
  _object(o) {
    let m = this.objects.get(o.name);
    if (!m) {
      const geom = o.shape === 'sphere' ? new THREE.SphereGeometry(o.radius_m, 16, 12)
        : new THREE.CylinderGeometry(o.radius_m, o.radius_m, o.height_m, 20).rotateX(Math.PI / 2);
      m = new THREE.Mesh(geom, new THREE.MeshStandardMaterial({ color: o.shape === 'sphere' ? 0xd8e030 : 0x99ccff }));
      m.name = `object:${o.name}`;
      this.robotRoot.add(m);
      this.objects.set(o.name, m);
    }
    return m;
  }

  // The drawn skeleton's points, in the torso frame [m].
  humanPoints() {
    const out = {};
    for (const [name, m] of this.joints) out[name] = m.position.toArray();
    return out;
  }

  // The drawn sensors: {name: {p_m, q}} in the torso frame, q as [w, x, y, z].
  sensorPoses() {
    const out = {};
    for (const [name, m] of this.sensors) {
      const q = m.quaternion;
      out[name] = { p_m: m.position.toArray(), q: [q.w, q.x, q.y, q.z] };
    }
    return out;
  }

  // The drawn objects' centres and the table's top, in the robot's base frame [m].
  objectPositions() {
    const out = {};
    for (const [name, m] of this.objects) out[name] = m.position.toArray();
    return { objects: out, table_top_z_m: this.table ? this.table.position.z + this.table.geometry.parameters.depth / 2 : null };
  }

  // The drawn robot links' origins, in the robot's base frame [m].
  robotLinkPositions(names) {
    if (!this.robot) return {};
    this.robotRoot.updateMatrixWorld(true);
    const inv = this.robotRoot.matrixWorld.clone().invert();
    const out = {};
    for (const n of names) {
      const link = this.robot.links[n] || this.robot.frames?.[n];
      if (!link) continue;
      out[n] = new THREE.Vector3().setFromMatrixPosition(link.matrixWorld).applyMatrix4(inv).toArray();
    }
    return out;
  }
}
