// The page's maths in float64, as the Python code does it: vectors, the camera's view and
// projection (model/camera.py), the orbit control (model/controls.py), the sun's direction
// (model/atmosphere.py) and the mip sizes (skies/texels.py). Each export is a mirror that
// mirrors.js names with its Python counterpart, and tests/web/test_page_mirrors.py holds.

import { PageError } from "./errors.js";

export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (v) => Math.sqrt(dot3(v, v));

// [the unit vector, the length]; a zero vector gives [[0, 0, 0], 0].
export function unit(v) {
  const length = norm(v);
  return length === 0 ? [[0, 0, 0], 0] : [[v[0] / length, v[1] / length, v[2] / length], length];
}

// Row-major 4x4 (m[4 r + c]) acting on column vectors, as the Python code's numpy arrays.
export function viewMatrix(eye, target, up) {
  const [forward, length] = unit(sub(target, eye));
  if (!(length >= 1e-9)) throw new PageError("the eye and the target must be different points");
  const unitUp = unit(up)[0];
  let right = cross(forward, unitUp);
  if (norm(right) < 1e-9) {
    // Straight along up: the view nudged by 1e-4 gives the roll, as three.js's lookAt
    // and camera.py find it.
    const nudge = Math.abs(unitUp[2]) === 1 ? [1e-4, 0, 0] : [0, 0, 1e-4];
    const back = unit(forward.map((f, k) => -f + nudge[k]))[0];
    right = cross(back.map((b) => -b), unitUp);
    const along = dot3(right, forward);
    right = right.map((r, k) => r - along * forward[k]); // square to the view
    if (norm(right) < 1e-12) {
      const magnitudes = forward.map(Math.abs);
      const axis = magnitudes.indexOf(Math.min(...magnitudes)); // the world axis least aligned
      right = cross(forward, [0, 1, 2].map((k) => (k === axis ? 1 : 0)));
    }
  }
  right = unit(right)[0];
  const trueUp = cross(right, forward);
  const back = [-forward[0], -forward[1], -forward[2]];
  return [...right, -dot3(right, eye), ...trueUp, -dot3(trueUp, eye), ...back, -dot3(back, eye), 0, 0, 0, 1];
}

export function perspective(fovDegrees, aspect, near, far) {
  const f = 1 / Math.tan((fovDegrees * Math.PI) / 180 / 2);
  const m = new Array(16).fill(0);
  m[0] = f / aspect;
  m[5] = f;
  m[10] = far / (near - far);
  m[11] = (near * far) / (near - far);
  m[14] = -1;
  return m;
}

export function multiply(a, b) {
  const m = new Array(16).fill(0);
  for (let r = 0; r < 4; r++)
    for (let c = 0; c < 4; c++) {
      let sum = 0;
      for (let k = 0; k < 4; k++) sum += a[4 * r + k] * b[4 * k + c];
      m[4 * r + c] = sum;
    }
  return m;
}

// A camera: {eye, target, fov, near, far, up}.
export function cameraMatrices(camera, aspect) {
  const projection = perspective(camera.fov, aspect, camera.near, camera.far);
  const view = viewMatrix(camera.eye, camera.target, camera.up);
  const direction = unit(sub(camera.target, camera.eye))[0];
  const skyView = viewMatrix([0, 0, 0], direction, camera.up);
  return {
    viewProj: multiply(projection, view),
    skyViewProj: multiply(projection, skyView),
    focal: projection[5],
    near: camera.near,
    far: camera.far,
  };
}

export function orbitEye(time, orbit) {
  // Reduced modulo 2 pi in float64 first, as orbit_eye does (% is C's fmod).
  const a = (orbit.speed * time) % (2 * Math.PI);
  return [orbit.radius * Math.cos(a), orbit.height + orbit.bob * Math.sin(2 * a), orbit.radius * Math.sin(a)];
}

// The scene's camera rig (scene.json's scene.camera) at `time` seconds.
export function cameraAt(rig, time) {
  const eye = rig.eye ?? orbitEye(time, rig.orbit);
  return { eye, target: rig.target, fov: rig.fov, near: rig.near, far: rig.far, up: [0, 1, 0] };
}

// The window's orbit control: the scene's camera until a drag.
export class OrbitControl {
  constructor(rig, controls) {
    this.rig = rig;
    this.controls = controls;
    this.reset();
  }

  reset() {
    this.manual = false;
    this.azimuth = this.elevation = this.radius = 0;
    this.zoom = 1;
  }

  camera(time) {
    const scripted = cameraAt(this.rig, time);
    if (!this.manual && this.zoom === 1) return scripted;
    const target = scripted.target;
    let offset;
    if (this.manual) {
      const c = Math.cos(this.elevation);
      offset = [c * Math.cos(this.azimuth), Math.sin(this.elevation), c * Math.sin(this.azimuth)].map(
        (x) => this.radius * x,
      );
    } else {
      offset = sub(scripted.eye, target);
    }
    return { ...scripted, eye: offset.map((x, i) => target[i] + x * this.zoom), up: [0, 1, 0] };
  }

  drag(dx, dy, current) {
    const c = this.controls;
    if (!this.manual) {
      const offset = sub(current.eye, current.target);
      const distance = norm(offset);
      this.azimuth = Math.atan2(offset[2], offset[0]);
      this.elevation = Math.asin(offset[1] / distance);
      this.radius = distance / this.zoom;
      this.manual = true;
    }
    this.azimuth += dx * c.drag_radians_per_pixel;
    const elevation = this.elevation + dy * c.drag_radians_per_pixel;
    this.elevation = Math.min(c.max_elevation, Math.max(-c.max_elevation, elevation));
  }

  // dy > 0 scrolls down, towards the user: zoom out, as the window does.
  wheel(dy) {
    const c = this.controls;
    const zoom = this.zoom * c.wheel_zoom_per_notch ** (dy / c.wheel_units_per_notch);
    this.zoom = Math.min(c.zoom_range[1], Math.max(c.zoom_range[0], zoom));
  }
}

// The sun's elevation after a "sun up" or "sun down" key, within -90 .. 90 degrees.
export function steppedElevation(elevation, action, step) {
  return Math.min(90, Math.max(-90, elevation + (action === "sun up" ? step : -step)));
}

// The sun's [elevation, azimuth] at `time` seconds on its path [start, end, seconds]:
// each angle linear from start to end, held before and after.
export function sunOnPath(path, time) {
  const [[e0, a0], [e1, a1], seconds] = path;
  const f = Math.min(Math.max(time / seconds, 0), 1);
  return [e0 + (e1 - e0) * f, a0 + (a1 - a0) * f];
}

// The unit direction towards the sun from its angles in degrees (azimuth 0 along -Z).
export function sunDirection(elevation, azimuth) {
  const [e, a] = [(elevation * Math.PI) / 180, (azimuth * Math.PI) / 180];
  return [Math.sin(a) * Math.cos(e), Math.sin(e), -Math.cos(a) * Math.cos(e)];
}

// The side of a cube's mip `level` whose level 0 is `size` texels.
export const mipSize = (size, level) => Math.max(1, size >> level);
