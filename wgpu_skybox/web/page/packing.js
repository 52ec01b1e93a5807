// Bytes: base64 as scene.json carries them, and the uniforms and instances packed as
// float32 at the offsets plan/uniforms.py gives (scene.json's frame_layout and
// instance_layout). Mirrors, named with their Python counterparts in mirrors.js.

export function fromBase64(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes;
}

export function toBase64(bytes) {
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}

// The Frame struct of shaders/common.wgsl; `matrices` from cameraMatrices.
export function packFrame(data, matrices, eye, height) {
  const { size, offsets } = data.frame_layout;
  const f = new Float32Array(size / 4);
  const put = (name, values) => f.set(values, offsets[name] / 4);
  const columnMajor = (m) => [0, 1, 2, 3].flatMap((c) => [m[c], m[4 + c], m[8 + c], m[12 + c]]);
  const scene = data.scene;
  put("view_proj", columnMajor(matrices.viewProj));
  put("sky_view_proj", columnMajor(matrices.skyViewProj));
  put("eye", [...eye, 1]);
  put("sun", [...scene.sun, 0]);
  put("background", [...scene.background, 1]);
  put("pixel_angle", [2 / (matrices.focal * Math.max(height, 1))]);
  put("near", [matrices.near]);
  put("far", [matrices.far]);
  const floor = scene.floor;
  if (floor) {
    put("floor_tint", floor.tint);
    for (const key of ["half_size", "light", "dark", "cell_size", "reflection"]) put(`floor_${key}`, [floor[key]]);
  }
  return f;
}

// One instance a sphere, with the metals of sphereMaterials.
export function packInstances(data, materials) {
  const { size, offsets } = data.instance_layout;
  const f = new Float32Array((size / 4) * data.scene.spheres.length);
  data.scene.spheres.forEach((s, i) => {
    f.set([...s.center, s.radius], (i * size + offsets.center_radius) / 4);
    f.set(materials[i], (i * size + offsets.material) / 4);
    f[(i * size + offsets.roughness) / 4] = s.roughness;
  });
  return f;
}

// The tone map's uniform (plan/uniforms.py tone_map_bytes): the frame's key, the bits of
// its time as float32 (0 for a still scene), which the dither hashes with each pixel.
export function packToneMap(time, still) {
  const words = new Uint32Array(4);
  if (!still) words[0] = new Uint32Array(Float32Array.of(time).buffer)[0];
  return words;
}

// A uniform of the sky's build (plan/compute.py ResourcePlan): its float32 words, its
// u32 words put in; as u32 bits (the words exactly).
export function uniformWords(resource) {
  const words = new Float32Array(resource.floats);
  const bits = new Uint32Array(words.buffer);
  for (const [index, value] of resource.uints) bits[index] = value;
  return bits;
}

// The names of the build's steps that read a resource of `changed`, or what such a step
// writes, in order, but for those planned to run once.
export function stepsReading(steps, changed) {
  const dirty = new Set(changed);
  const again = [];
  for (const step of steps) {
    if (step.again !== "once" && step.reads.some((r) => dirty.has(r))) {
      again.push(step.name);
      step.writes.forEach((r) => dirty.add(r));
    }
  }
  return again;
}
