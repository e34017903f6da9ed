// The 3-D view (three.js): robot links, tool and scene objects from /v1/scene, posed per
// replay frame from /v1/scene/poses; allowed tool poses from /v1/instances. World z is up.

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { CSS2DObject, CSS2DRenderer } from "three/addons/renderers/CSS2DRenderer.js";

const ARM = [0xf28c28, 0xd9dde3];
const TOOL = { handle: 0x3f3f46, blade: 0xa1a7b0 };
const OBJECTS = { oven: 0x4b5563, pancake: 0xe2a74f };
const PALETTE = [0x60a5fa, 0x34d399, 0xf472b6, 0xfbbf24];

function geometryOf(shape) {
  switch (shape.kind) {
    case "cylinder": {
      const g = new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length ?? shape.height, 40);
      return g.rotateX(Math.PI / 2); // three's cylinders run along y; URDF and scene ones along z
    }
    case "capsule": return new THREE.CapsuleGeometry(shape.radius, shape.length, 8, 24).rotateX(Math.PI / 2);
    case "box": return new THREE.BoxGeometry(...shape.size);
    case "sphere": return new THREE.SphereGeometry(shape.radius, 32, 16);
    default: return null; // a mesh the viewer does not load
  }
}

function setPose(object, pose) {
  object.position.set(pose[0], pose[1], pose[2]);
  object.quaternion.set(pose[3], pose[4], pose[5], pose[6]);
}

function material(color, extra = {}) {
  return new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.1, ...extra });
}

export class SceneView {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    Object.assign(this.labels.domElement.style, { position: "absolute", top: "0", pointerEvents: "none" });
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f5);
    this.camera = new THREE.PerspectiveCamera(38, 1, 0.02, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(1.3, 0.42, 1.5);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.4, -0.32, 1.0);
    this.controls.update();
    this.controls.addEventListener("change", () => this.render());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(2, 1.5, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 40, 0xb8bfca, 0xd5d9e0);
    grid.rotateX(Math.PI / 2);
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(0.25));

    this.robot = new THREE.Group();
    this.objects = new THREE.Group();
    this.instances = new THREE.Group();
    this.trail = null;
    this.scene.add(this.robot, this.objects, this.instances);
    this.links = [];
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (!w || !h) return;
    this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
  }

  /** Build the robot's link meshes and the scene's objects from a /v1/scene answer. */
  setView(view) {
    this.view = view;
    this.robot.clear();
    this.objects.clear();
    const tools = new Set(Object.values(view.tool_frames));
    let arm = 0;
    this.links = view.links.map((link) => {
      const geometry = geometryOf(link.shape);
      if (!geometry) return null;
      let color;
      if (tools.has(link.frame)) color = link.shape.kind === "box" ? TOOL.blade : TOOL.handle;
      else color = ARM[arm++ % 2];
      const mesh = new THREE.Mesh(geometry, material(color, tools.has(link.frame) ? { metalness: 0.5 } : {}));
      mesh.userData = { link: link.name, frame: link.frame, tool: tools.has(link.frame) };
      this.robot.add(mesh);
      return mesh;
    });
    view.objects.forEach((object, i) => {
      const group = new THREE.Group();
      setPose(group, object.pose);
      const geometry = object.shape ? geometryOf(object.shape) : null;
      if (geometry) {
        const color = OBJECTS[object.name] ?? PALETTE[i % PALETTE.length];
        group.add(new THREE.Mesh(geometry, material(color, { roughness: 0.8 })));
      } else {
        group.add(new THREE.AxesHelper(0.08));
      }
      if (!object.shape) { this.objects.add(group); return; }
      const tag = document.createElement("div");
      tag.className = "label3d";
      tag.textContent = object.name;
      Object.assign(tag.style, { font: "11px system-ui, sans-serif", color: "#1f2937",
        background: "rgba(255,255,255,.8)", padding: "0 4px", borderRadius: "3px" });
      const label = new CSS2DObject(tag);
      // at the rim facing the default camera, so stacked objects' labels do not overlap
      const rim = (object.shape.radius ?? Math.max(...(object.shape.size ?? [0])) / 2) * 0.75;
      label.position.set(rim, rim, (object.shape.height ?? object.shape.size?.[2] ?? 0) / 2);
      group.add(label);
      this.objects.add(group);
    });
    this.setPoses(view.poses[0]);
  }

  setPoses(poses) {
    poses.forEach((pose, i) => { if (this.links[i]) setPose(this.links[i], pose); });
    this.render();
  }

  /** The path of the tool's blade (the last tool shape) over all frames. */
  setTrail(frames) {
    if (this.trail) { this.scene.remove(this.trail); this.trail.geometry.dispose(); this.trail = null; }
    if (!frames) return;
    const index = this.links.findLastIndex((mesh) => mesh?.userData.tool);
    if (index < 0) return;
    const points = frames.map((poses) => new THREE.Vector3(poses[index][0], poses[index][1], poses[index][2]));
    const geometry = new THREE.BufferGeometry().setFromPoints(points);
    this.trail = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x2563eb }));
    this.scene.add(this.trail);
    this.render();
  }

  /** Draw the tool at each allowed pose of each group (colours per group); returns colours. */
  showInstances(answer) {
    this.clearInstances();
    const colours = [0x2563eb, 0xdc2626];
    answer.groups.forEach((group, g) => {
      const colour = colours[g % colours.length];
      for (const pose of group.poses) {
        const tool = new THREE.Group();
        setPose(tool, pose);
        for (const shape of answer.tool_shapes) {
          const geometry = geometryOf(shape.shape);
          if (!geometry) continue;
          const mesh = new THREE.Mesh(geometry, material(colour, { transparent: true, opacity: 0.55 }));
          setPose(mesh, shape.pose);
          tool.add(mesh);
        }
        this.instances.add(tool);
      }
    });
    this.robot.visible = false;
    if (this.trail) this.trail.visible = false;
    this.render();
    return colours.map((c) => `#${c.toString(16).padStart(6, "0")}`);
  }

  clearInstances() {
    this.instances.clear();
    this.robot.visible = true;
    if (this.trail) this.trail.visible = true;
    this.render();
  }
}
