// What the scene is at a time, as the Python code decides it: the metals and their cycle
// (model/materials.py), whether frames move, whether the eye is outside the spheres and
// which draws a drawing holds (gpu/frame_bindings.py, gpu/executor.py). Mirrors, named
// with their Python counterparts in mirrors.js.

import { dot3, sub } from "./maths.js";

// scene.json's `materials`: {presets, cycle, seconds_per_metal}.
export function cycleMaterial(materials, time) {
  const { presets, cycle, seconds_per_metal: seconds } = materials;
  let u = (time % (seconds * cycle.length)) / seconds;
  if (u < 0) u += cycle.length;
  const base = Math.floor(u);
  const f = u - base;
  const a = presets[cycle[base % cycle.length]];
  const b = presets[cycle[(base + 1) % cycle.length]];
  return a.map((x, i) => x + (b[i] - x) * f);
}

export function materialAt(materials, material, time) {
  if (material === "cycle") return cycleMaterial(materials, time);
  if (material === "diffuse") throw new Error("a diffuse sphere has no metal");
  if (typeof material === "string") return materials.presets[material].slice();
  return material.slice();
}

// Every sphere's metal in instance order; `override` (a name or "cycle") for all.
// A diffuse sphere's instance holds its albedo and a reflectivity of -1 (sphere.wgsl),
// and no metal overrides it.
export function sphereMaterials(data, time, override = null) {
  return data.scene.spheres.map((s) => (s.albedo ? [...s.albedo, -1] : materialAt(data.materials, override ?? s.material, time)));
}

// Whether frames differ over time: something moves (the plan's per-frame values, or a
// cycling metal: `override` applies to metal spheres alone) and time runs.
export function animated(data, override, paused) {
  const metals = data.scene.spheres.filter((s) => !s.albedo);
  const moving =
    data.plan.per_frame.includes("camera") ||
    data.plan.per_frame.includes("sun") ||
    (metals.length > 0 && (override ?? null) === "cycle") ||
    (override === null && metals.some((s) => s.material === "cycle"));
  return moving && !paused;
}

export function outsideSpheres(eye, spheres, skip = null) {
  return spheres.every((s, i) => {
    if (i === skip) return true;
    const d = sub(eye, s.center);
    return Math.sqrt(dot3(d, d)) > s.radius * (1 + 1e-6);
  });
}

// Whether a draw belongs in the frame (insideProbe null) or in the faces of the probe of
// sphere `insideProbe`, which leave that sphere out.
export function drawn(draw, insideProbe) {
  if (draw.where === "outside probes") return insideProbe === null;
  if (draw.where === "inside probes") return insideProbe !== null && draw.first !== insideProbe;
  return draw.where === "everywhere";
}
