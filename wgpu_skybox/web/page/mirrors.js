// The mirror contract: what the page computes itself that the Python code computes too.
// Every export of the mirrored modules is one function here, named with its Python
// counterpart (module.attribute); tests/web/test_page_mirrors.py runs each pair over seeded
// random inputs, in node and in Python, and fails on a pair missing from this list.

import * as maths from "./maths.js";
import * as packing from "./packing.js";
import * as scene from "./scene.js";

export const MIRRORED_MODULES = { "maths.js": maths, "scene.js": scene, "packing.js": packing };

export const MIRRORS = {
  // maths.js: vectors, matrices, the camera, the orbit, the sun, the mips
  sub: "numpy.subtract",
  dot3: "numpy.dot",
  cross: "wgpu_skybox.model.camera._cross",
  unit: "wgpu_skybox.model.camera._unit",
  viewMatrix: "wgpu_skybox.model.camera.look_at",
  perspective: "wgpu_skybox.model.camera.perspective",
  multiply: "numpy.matmul",
  cameraMatrices: "wgpu_skybox.model.camera.Camera", // projection @ view, @ sky_view
  orbitEye: "wgpu_skybox.model.camera.orbit_eye",
  cameraAt: "wgpu_skybox.model.scene.CameraRig.at",
  OrbitControl: "wgpu_skybox.model.controls.OrbitControl",
  steppedElevation: "wgpu_skybox.model.controls.stepped_elevation",
  sunDirection: "wgpu_skybox.model.atmosphere.sun_direction",
  sunOnPath: "wgpu_skybox.model.atmosphere.sun_on_path",
  mipSize: "wgpu_skybox.skies.texels.mip_size",
  // scene.js: the metals, what moves, the spheres, which draws a drawing holds
  cycleMaterial: "wgpu_skybox.model.materials.cycle_material",
  materialAt: "wgpu_skybox.model.materials.material_at",
  sphereMaterials: "wgpu_skybox.model.materials.sphere_materials",
  animated: "wgpu_skybox.outputs.window.SkyboxWindow.animated",
  outsideSpheres: "wgpu_skybox.gpu.frame_bindings.outside_spheres",
  drawn: "wgpu_skybox.gpu.executor.drawn",
  // packing.js: bytes
  fromBase64: "base64.b64decode",
  toBase64: "base64.b64encode",
  packFrame: "wgpu_skybox.plan.uniforms.frame_bytes",
  packInstances: "wgpu_skybox.plan.uniforms.sphere_instances",
  packToneMap: "wgpu_skybox.plan.uniforms.tone_map_bytes",
  uniformWords: "wgpu_skybox.gpu.compute.uniform_words",
  stepsReading: "wgpu_skybox.plan.changes.steps_reading",
};
