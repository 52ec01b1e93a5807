// wgpu-skybox in the browser: the scene of scene.json drawn with the same WGSL as the
// desktop. Everything the page builds comes from scene.json (written by the Python
// code): the passes of the render plan, their pipeline states, the uniform layouts,
// the meshes and the metals. Camera and metal maths follow wgpu_skybox/camera.py,
// materials.py and window.py, in float64 until the uniforms are packed as float32.

const api = (window.skybox = {});
let readyResolve, readyReject;
api.ready = new Promise((resolve, reject) => {
  readyResolve = resolve;
  readyReject = reject;
});
api.ready.catch(() => {}); // a failure is shown on the page, not as an unhandled rejection

class PageError extends Error {}

let failed = false;
function fail(error) {
  if (failed) return;
  failed = true;
  const text = error instanceof PageError ? error.message : `unexpected error: ${error?.message ?? error}`;
  document.getElementById("message-text").textContent = text;
  document.body.classList.add("failed");
  readyReject(new Error(text));
}

// requestAnimationFrame, but a browser that never runs it (seen in headed Chromium
// without a usable GPU compositor) gets a message instead of "starting…" for ever.
// A hidden tab runs no frames either, rightly: the wait starts again while it is hidden.
const FRAME_WAIT_MS = 10000;
function nextFrame(callback) {
  let timer = null;
  const arm = () => {
    timer = setTimeout(() => {
      if (document.visibilityState !== "visible") return arm();
      fail(
        new PageError(
          `the browser drew no frame in ${FRAME_WAIT_MS / 1000} s (requestAnimationFrame never ran): ` +
            "enable hardware acceleration (chrome://gpu says whether it is on), or try another browser",
        ),
      );
    }, FRAME_WAIT_MS);
  };
  arm();
  requestAnimationFrame((time) => {
    clearTimeout(timer);
    callback(time);
  });
}

// -- maths (float64), as camera.py ------------------------------------------------------

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot3 = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
function unit(v) {
  const length = Math.sqrt(dot3(v, v));
  return length === 0 ? [[0, 0, 0], 0] : [[v[0] / length, v[1] / length, v[2] / length], length];
}

// Row-major 4x4 (m[4 r + c]) acting on column vectors, as the Python code's numpy arrays.
export function viewMatrix(eye, target, up) {
  const [forward, length] = unit(sub(target, eye));
  if (!(length >= 1e-9)) throw new PageError("the eye and the target must be different points");
  let right = cross(forward, unit(up)[0]);
  if (Math.sqrt(dot3(right, right)) < 1e-9) {
    const magnitudes = forward.map(Math.abs);
    const axis = magnitudes.indexOf(Math.min(...magnitudes)); // the world axis least aligned
    right = cross(forward, [0, 1, 2].map((k) => (k === axis ? 1 : 0)));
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

function multiply(a, b) {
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
function cameraMatrices(camera, aspect) {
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

function orbitEye(time, orbit) {
  // Reduced modulo 2 pi in float64 first, as orbit_eye does (% is C's fmod).
  const a = (orbit.speed * time) % (2 * Math.PI);
  return [orbit.radius * Math.cos(a), orbit.height + orbit.bob * Math.sin(2 * a), orbit.radius * Math.sin(a)];
}

// -- the scene's clock, metals and camera ----------------------------------------------

class SceneMaths {
  constructor(data) {
    this.data = data;
    this.rig = data.scene.camera;
    this.materials = data.materials;
  }

  cameraAt(time) {
    const rig = this.rig;
    const eye = rig.eye ?? orbitEye(time, rig.orbit);
    return { eye, target: rig.target, fov: rig.fov, near: rig.near, far: rig.far, up: [0, 1, 0] };
  }

  cycleMaterial(time) {
    const { presets, cycle, seconds_per_metal: seconds } = this.materials;
    let u = (time % (seconds * cycle.length)) / seconds;
    if (u < 0) u += cycle.length;
    const base = Math.floor(u);
    const f = u - base;
    const a = presets[cycle[base % cycle.length]];
    const b = presets[cycle[(base + 1) % cycle.length]];
    return a.map((x, i) => x + (b[i] - x) * f);
  }

  materialAt(material, time) {
    if (material === "cycle") return this.cycleMaterial(time);
    if (material === "diffuse") throw new Error("a diffuse sphere has no metal");
    if (typeof material === "string") return this.materials.presets[material].slice();
    return material.slice();
  }

  // Every sphere's metal in instance order; `override` (a name or "cycle") for all.
  // A diffuse sphere's instance holds its albedo and a reflectivity of -1 (sphere.wgsl),
  // and no metal overrides it.
  sphereMaterials(time, override = null) {
    return this.data.scene.spheres.map((s) => (s.albedo ? [...s.albedo, -1] : this.materialAt(override ?? s.material, time)));
  }

  animated(override, paused) {
    const spheres = this.data.scene.spheres;
    const moving =
      this.data.plan.per_frame.includes("camera") ||
      (spheres.length > 0 && (override ?? null) === "cycle") ||
      (override === null && spheres.some((s) => s.material === "cycle"));
    return moving && !paused;
  }
}

// The window's orbit control (window.py, OrbitControl): the scene's camera until a drag.
class OrbitControl {
  constructor(maths, controls) {
    this.maths = maths;
    this.controls = controls;
    this.reset();
  }

  reset() {
    this.manual = false;
    this.azimuth = this.elevation = this.radius = 0;
    this.zoom = 1;
  }

  camera(time) {
    const scripted = this.maths.cameraAt(time);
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
      const distance = Math.sqrt(dot3(offset, offset));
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

function outsideSpheres(eye, spheres, skip = null) {
  return spheres.every((s, i) => {
    if (i === skip) return true;
    const d = sub(eye, s.center);
    return Math.sqrt(dot3(d, d)) > s.radius * (1 + 1e-6);
  });
}

// -- bytes ----------------------------------------------------------------------------

function fromBase64(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes;
}

function toBase64(bytes) {
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  }
  return btoa(text);
}

// The Frame struct of shaders/common.wgsl, at the offsets uniforms.py gives.
function packFrame(data, matrices, eye, height) {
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

function packInstances(data, materials) {
  const { size, offsets } = data.instance_layout;
  const f = new Float32Array((size / 4) * data.scene.spheres.length);
  data.scene.spheres.forEach((s, i) => {
    f.set([...s.center, s.radius], (i * size + offsets.center_radius) / 4);
    f.set(materials[i], (i * size + offsets.material) / 4);
    f[(i * size + offsets.roughness) / 4] = s.roughness;
  });
  return f;
}

// -- GPU objects shared by every target: modules, the sky cube, meshes ------------------

async function checkedModule(device, label, code) {
  const module = device.createShaderModule({ label, code });
  const info = await module.getCompilationInfo();
  const errors = info.messages.filter((m) => m.type === "error");
  if (errors.length) {
    const lines = errors.map((m) => `line ${m.lineNum}: ${m.message}`).join("\n");
    throw new PageError(`the shader "${label}" does not compile on this browser's WebGPU:\n${lines}`);
  }
  return module;
}

class Mesh {
  constructor(device, name, mesh) {
    const make = (bytes, usage, what) => {
      const buffer = device.createBuffer({ label: `${name} ${what}`, size: bytes.byteLength, usage, mappedAtCreation: true });
      new Uint8Array(buffer.getMappedRange()).set(bytes);
      buffer.unmap();
      return buffer;
    };
    this.vertices = make(fromBase64(mesh.vertices), GPUBufferUsage.VERTEX, "vertex buffer");
    this.indices = make(fromBase64(mesh.indices), GPUBufferUsage.INDEX, "index buffer");
    this.count = mesh.count;
  }

  draw(pass, instances = 1, firstInstance = 0) {
    pass.setVertexBuffer(0, this.vertices);
    pass.setIndexBuffer(this.indices, "uint32");
    pass.drawIndexed(this.count, instances, 0, 0, firstInstance);
  }
}

class Shared {
  static async create(device, data, sources) {
    const shared = new Shared(device, data);
    await shared.build(sources);
    return shared;
  }

  constructor(device, data) {
    this.device = device;
    this.data = data;
    this.settings = data.settings;
    this.modules = new Map();
    this.meshes = Object.fromEntries(Object.entries(data.meshes).map(([name, m]) => [name, new Mesh(device, name, m)]));
  }

  async build(sources) {
    const { device, data } = this;
    const source = (files) => files.map((name) => sources[name]).join("\n");
    for (const pass of data.plan.passes) {
      const key = pass.shader.join("+");
      if (!this.modules.has(key)) this.modules.set(key, await checkedModule(device, `${pass.pipeline} shader`, source(pass.shader)));
    }
    this.sources = sources;
    const frameEntries = [{ binding: 0, visibility: GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT, buffer: { type: "uniform" } }];
    // The sky's irradiance (nine harmonics), only for a scene with diffuse surfaces.
    this.irradianceBuffer = null;
    if (data.plan.cubemap?.irradiance) {
      this.irradianceBuffer = device.createBuffer({ label: "sky irradiance harmonics", size: this.data.irradiance_bytes, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
      frameEntries.push({ binding: 1, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "read-only-storage" } });
    }
    this.frameLayout = device.createBindGroupLayout({ label: "frame bind group layout", entries: frameEntries });
    this.environmentLayout = null;
    if (data.plan.passes.some((p) => p.environment === "cube")) {
      const format = data.plan.cubemap?.format ?? "rgba8unorm";
      const filterable = format !== "rgba32float" || device.features.has("float32-filterable");
      this.environmentLayout = device.createBindGroupLayout({
        label: "environment bind group layout",
        entries: [
          { binding: 0, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: filterable ? "float" : "unfilterable-float", viewDimension: "cube" } },
          { binding: 1, visibility: GPUShaderStage.FRAGMENT, sampler: { type: filterable ? "filtering" : "non-filtering" } },
        ],
      });
      // Clamp-to-edge on every axis so face edges do not bleed (cube_texture.py).
      const filter = filterable ? "linear" : "nearest";
      this.sampler = device.createSampler({
        label: "sky sampler",
        magFilter: filter,
        minFilter: filter,
        mipmapFilter: filter, // a rough metal's level is fractional
        addressModeU: "clamp-to-edge",
        addressModeV: "clamp-to-edge",
        addressModeW: "clamp-to-edge",
      });
    }
    this.cube = null;
    if (data.plan.cubemap) {
      device.pushErrorScope("validation");
      this.cube = await this.makeCube(data.plan.cubemap);
      await device.queue.onSubmittedWorkDone();
      this.freeScratch();
      const error = await device.popErrorScope();
      if (error) throw new PageError(`the sky could not be made on this browser's GPU: ${error.message}`);
      this.skyEnvironment = this.environmentBindGroup(this.cube.createView({ dimension: "cube", arrayLayerCount: 6 }), "sky environment");
    }
  }

  // The sky's cube as sky_cube.py makes it: baked, uploaded from the site's texels, or
  // converted from its panorama; its GGX mips and its irradiance when the plan asks.
  async makeCube(cubemap) {
    const srgb = cubemap.srgb && cubemap.format === "rgba8unorm";
    const images = this.data.sky_texels;
    let texture;
    if (cubemap.layout === "atmosphere") texture = await this.bakeAtmosphere(cubemap);
    else if (!images) texture = await this.bake(cubemap);
    else if (images.kind === "layers") texture = await this.uploadLayers(cubemap, images, srgb);
    else texture = await this.convertPanorama(cubemap, images, srgb);
    if (srgb && texture.format !== "rgba8unorm-srgb") texture = this.asSrgb(texture);
    return this.derived(cubemap, texture, srgb);
  }

  // The mips and the irradiance of a cube's level 0, where the plan asks for them.
  async derived(cubemap, texture, srgb = false) {
    if (cubemap.mip_levels > 1) texture = await this.withMips(cubemap, texture, srgb);
    if (cubemap.irradiance) await this.projectIrradiance(texture, cubemap.size);
    return texture;
  }

  // The atmosphere's sky as atmosphere_bake.AtmosphereBaker builds it: the plan's
  // passes (their WGSL files, entry points, constants and bindings) run as they are.
  async bakeAtmosphere(cubemap) {
    const device = this.device;
    const plan = cubemap.atmosphere;
    const block = fromBase64(this.data.atmosphere.parameters);
    const luts = {};
    for (const pass of plan.passes.filter((p) => p.target !== "cube")) {
      luts[pass.target] = device.createTexture({
        label: `atmosphere ${pass.name}`,
        size: pass.size,
        format: this.data.atmosphere.lut_format,
        usage: GPUTextureUsage.STORAGE_BINDING | GPUTextureUsage.TEXTURE_BINDING,
      });
    }
    const levelZero = this.cubeTexture(cubemap.size, cubemap.format);
    const parameters = this.buffer(block, GPUBufferUsage.UNIFORM, "atmosphere parameters");
    const grid = this.gridBuffer(cubemap.size, "atmosphere cube grid");
    const sampler = device.createSampler({ label: "atmosphere LUT sampler", magFilter: "linear", minFilter: "linear" });
    // The sun as a light, written by the bake and kept out of the irradiance's harmonics.
    const sunLight = device.createBuffer({ label: "atmosphere sun light", size: this.data.sun_light_bytes, usage: GPUBufferUsage.STORAGE });
    const { sources } = this;
    const passes = [];
    for (const pass of plan.passes) {
      const code = pass.shader.map((name) => (name === "storage_out" ? sources.storage_out.replaceAll("TEXEL_FORMAT", cubemap.format) : sources[name])).join("\n");
      const module = await checkedModule(device, `atmosphere ${pass.name} shader`, code);
      const pipeline = device.createComputePipeline({
        label: `atmosphere ${pass.name} pipeline`,
        layout: "auto",
        compute: { module, entryPoint: pass.entry, constants: Object.fromEntries(pass.constants) },
      });
      const resources = {
        parameters: () => ({ buffer: parameters }),
        grid: () => ({ buffer: grid }),
        "sun light": () => ({ buffer: sunLight }),
        sampler: () => sampler,
        "lut out": () => luts[pass.target].createView(),
        transmittance: () => luts.transmittance.createView(),
        multiscatter: () => luts.multiscatter.createView(),
        faces: () => levelZero.createView({ dimension: "2d-array", baseMipLevel: 0, mipLevelCount: 1, arrayLayerCount: 6 }),
      };
      const entries = pass.bindings.map(([binding, name]) => ({ binding, resource: resources[name]() }));
      const bindGroup = device.createBindGroup({ label: `atmosphere ${pass.name} bind group`, layout: pipeline.getBindGroupLayout(0), entries });
      passes.push({ pass, pipeline, bindGroup });
    }
    this.atmosphere = { cubemap, block, parameters, levelZero, passes, sunLight, elevation: plan.model.sun_elevation, azimuth: plan.model.sun_azimuth };
    this.runAtmosphere(passes);
    return levelZero;
  }

  runAtmosphere(passes) {
    const encoder = this.device.createCommandEncoder({ label: "atmosphere encoder" });
    for (const { pass, pipeline, bindGroup } of passes) {
      const compute = encoder.beginComputePass({ label: `atmosphere ${pass.name}` });
      compute.setPipeline(pipeline);
      compute.setBindGroup(0, bindGroup);
      compute.dispatchWorkgroups(Math.ceil(pass.size[0] / 8), Math.ceil(pass.size[1] / 8), 1);
      compute.end();
    }
    this.device.queue.submit([encoder.finish()]);
  }

  // The atmosphere's sun by "sun up" or "sun down": only the passes that depend on it
  // run again (atmosphere.py's ComputePassPlan.sun), then the cube's mips and irradiance.
  async moveSun(action) {
    const sky = this.atmosphere;
    const step = this.data.controls.sun_step * (action === "sun up" ? 1 : -1);
    const elevation = Math.min(90, Math.max(-90, sky.elevation + step));
    if (elevation === sky.elevation) return false;
    const [e, a] = [(elevation * Math.PI) / 180, (sky.azimuth * Math.PI) / 180];
    const sun = new Float32Array(sky.block.buffer.slice(0));
    sun.set([Math.sin(a) * Math.cos(e), Math.sin(e), -Math.cos(a) * Math.cos(e)], this.data.atmosphere.sun_offset);
    this.device.queue.writeBuffer(sky.parameters, 0, sun);
    this.runAtmosphere(sky.passes.filter(({ pass }) => pass.sun));
    const replaced = this.cube;
    this.cube = await this.derived(sky.cubemap, sky.levelZero);
    this.skyEnvironment = this.environmentBindGroup(this.cube.createView({ dimension: "cube", arrayLayerCount: 6 }), "sky environment");
    await this.device.queue.onSubmittedWorkDone();
    // The mip chain this move replaced (level 0 is baked in place) and the move's
    // scratch buffers: frames encoded from now on bind the new chain.
    if (replaced !== this.cube && replaced !== sky.levelZero) replaced.destroy();
    this.freeScratch();
    sky.elevation = elevation; // said once the sky is there
    return true;
  }

  // WGSL names a storage texture's format in its type: the loader puts it in place of
  // TEXEL_FORMAT in storage_out.wgsl, as wgsl.compute_source does.
  async computeModule(shader, format) {
    const { sources } = this;
    const code = [sources.sky, sources.cube_grid, sources.storage_out.replaceAll("TEXEL_FORMAT", format), sources[shader]].join("\n");
    return checkedModule(this.device, `${shader} shader (${format})`, code);
  }

  gridBuffer(size, label, scratch = false) {
    const values = new ArrayBuffer(32);
    new Uint32Array(values, 16, 1)[0] = size;
    return (scratch ? this.scratchBuffer : this.buffer).call(this, values, GPUBufferUsage.UNIFORM, label);
  }

  buffer(values, usage, label) {
    const buffer = this.device.createBuffer({ label, size: Math.max(16, values.byteLength), usage: usage | GPUBufferUsage.COPY_DST });
    this.device.queue.writeBuffer(buffer, 0, values);
    return buffer;
  }

  // A buffer that one bake of the mips or the irradiance needs, freed after it.
  scratchBuffer(values, usage, label) {
    return this.asScratch(this.buffer(values, usage, label));
  }

  asScratch(buffer) {
    (this.scratch ??= []).push(buffer);
    return buffer;
  }

  // Call once the work that used the scratch buffers has been submitted and done.
  freeScratch() {
    for (const buffer of this.scratch ?? []) buffer.destroy();
    this.scratch = [];
  }

  async fetchTexels(images) {
    const response = await fetch(images.file, { cache: "no-store" });
    if (!response.ok) throw new PageError(`${images.file} could not be loaded (HTTP ${response.status}): serve the whole folder that 'wgpu-skybox web' wrote`);
    const bytes = new Uint8Array(await response.arrayBuffer());
    const expected = images.width * images.height * images.layers * this.data.texel_bytes[images.format];
    if (bytes.length !== expected) throw new PageError(`${images.file} holds ${bytes.length} bytes, not ${expected}: write the site again with 'wgpu-skybox web'`);
    return bytes;
  }

  cubeTexture(size, format, levels = 1) {
    const storage = format.endsWith("-srgb") ? 0 : GPUTextureUsage.STORAGE_BINDING;
    return this.device.createTexture({
      label: "sky cube texture",
      size: [size, size, 6],
      format,
      mipLevelCount: levels,
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC | storage,
    });
  }

  // An image sky's faces or cross, cut and turned by Python into the cube's six layers.
  async uploadLayers(cubemap, images, srgb) {
    const bytes = await this.fetchTexels(images);
    const texture = this.cubeTexture(cubemap.size, srgb ? "rgba8unorm-srgb" : cubemap.format);
    const row = cubemap.size * this.data.texel_bytes[cubemap.format];
    this.device.queue.writeTexture({ texture }, bytes, { bytesPerRow: row, rowsPerImage: cubemap.size }, [cubemap.size, cubemap.size, 6]);
    return texture;
  }

  // A panorama converted by equirect.wgsl, as gpu_bake.PanoramaConverter does.
  async convertPanorama(cubemap, images, srgb) {
    const device = this.device;
    const bytes = await this.fetchTexels(images);
    const source = device.createTexture({
      label: "panorama texture",
      size: [images.width, images.height],
      format: srgb ? "rgba8unorm-srgb" : cubemap.format,
      usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
    });
    device.queue.writeTexture({ texture: source }, bytes, { bytesPerRow: images.width * this.data.texel_bytes[cubemap.format] }, [images.width, images.height]);
    const texture = this.cubeTexture(cubemap.size, cubemap.format);
    const module = await this.computeModule("equirect", cubemap.format);
    const pipeline = device.createComputePipeline({
      label: `panorama conversion pipeline (${cubemap.format})`,
      layout: "auto",
      compute: { module, entryPoint: "cs_equirect", constants: { store_srgb: srgb ? 1 : 0 } },
    });
    const sampler = device.createSampler({ label: "panorama sampler", magFilter: "linear", minFilter: "linear", addressModeU: "repeat" });
    const bindGroup = device.createBindGroup({
      label: "panorama conversion bind group",
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: { buffer: this.gridBuffer(cubemap.size, "panorama conversion parameters") } },
        { binding: 9, resource: texture.createView({ dimension: "2d-array", arrayLayerCount: 6 }) },
        { binding: 4, resource: source.createView() },
        { binding: 5, resource: sampler },
      ],
    });
    this.dispatch("panorama conversion", pipeline, bindGroup, Math.ceil(cubemap.size / 8));
    return texture;
  }

  dispatch(label, pipeline, bindGroup, groups, encoder = null, layers = 1) {
    const own = encoder === null;
    encoder ??= this.device.createCommandEncoder({ label: `${label} encoder` });
    const compute = encoder.beginComputePass({ label: `${label} pass` });
    compute.setPipeline(pipeline);
    compute.setBindGroup(0, bindGroup);
    compute.dispatchWorkgroups(groups, groups, layers);
    compute.end();
    if (own) this.device.queue.submit([encoder.finish()]);
  }

  // The same texels in rgba8unorm-srgb, every level: decoded before filtering when
  // sampled (storage cannot write the sRGB format; a copy may change only sRGB-ness).
  asSrgb(texture) {
    const srgb = this.cubeTexture(texture.width, "rgba8unorm-srgb", texture.mipLevelCount);
    const encoder = this.device.createCommandEncoder({ label: "sky sRGB copy encoder" });
    for (let level = 0; level < texture.mipLevelCount; level++) {
      const n = Math.max(1, texture.width >> level);
      encoder.copyTextureToTexture({ texture, mipLevel: level }, { texture: srgb, mipLevel: level }, [n, n, 6]);
    }
    this.device.queue.submit([encoder.finish()]);
    return srgb;
  }

  // The GGX-prefiltered mip chain of prefilter.wgsl, as gpu_bake.Prefilter makes it.
  async withMips(cubemap, levelZero, srgb) {
    const device = this.device;
    const levels = cubemap.mip_levels;
    const chain = this.cubeTexture(cubemap.size, cubemap.format, levels);
    // Built once: a moving sun makes the chain again with each move.
    this.prefilterPipeline ??= device.createComputePipeline({
      label: `sky prefilter pipeline (${cubemap.format})`,
      layout: "auto",
      compute: { module: await this.computeModule("prefilter", cubemap.format), entryPoint: "cs_prefilter", constants: { store_srgb: srgb ? 1 : 0 } },
    });
    const pipeline = this.prefilterPipeline;
    const sampler = device.createSampler({ label: "sky prefilter sampler", magFilter: "linear", minFilter: "linear" });
    const encoder = device.createCommandEncoder({ label: "sky mip chain encoder" });
    encoder.copyTextureToTexture({ texture: levelZero }, { texture: chain }, [cubemap.size, cubemap.size, 6]);
    const source = levelZero.createView({ dimension: "cube", baseMipLevel: 0, mipLevelCount: 1 });
    for (let level = 1; level < levels; level++) {
      const n = Math.max(1, cubemap.size >> level);
      const lobe = new ArrayBuffer(16);
      new Float32Array(lobe, 0, 1)[0] = level / (levels - 1);
      new Uint32Array(lobe, 4, 1)[0] = cubemap.prefilter_samples;
      const bindGroup = device.createBindGroup({
        label: `sky prefilter level ${level} bind group`,
        layout: pipeline.getBindGroupLayout(0),
        entries: [
          { binding: 0, resource: { buffer: this.gridBuffer(n, "sky prefilter grid", true) } },
          { binding: 9, resource: chain.createView({ dimension: "2d-array", baseMipLevel: level, mipLevelCount: 1, arrayLayerCount: 6 }) },
          { binding: 6, resource: { buffer: this.scratchBuffer(lobe, GPUBufferUsage.UNIFORM, "sky prefilter lobe") } },
          { binding: 7, resource: source },
          { binding: 8, resource: sampler },
        ],
      });
      this.dispatch(`sky prefilter level ${level}`, pipeline, bindGroup, Math.ceil(n / 8), encoder, 6); // z: the face
    }
    device.queue.submit([encoder.finish()]);
    if (!srgb) return chain;
    const copy = this.asSrgb(chain);
    chain.destroy(); // its copy is submitted: the chain itself is no longer needed
    return copy;
  }

  // The sky's irradiance as nine harmonics (irradiance.wgsl), as irradiance.py does.
  async projectIrradiance(texture, size) {
    const device = this.device;
    if (!this.irradiancePipelines) {
      const module = await checkedModule(device, "sky irradiance shader", [this.sources.cube_grid, this.sources.irradiance].join("\n"));
      this.irradiancePipelines = ["partials", "total"].map((name) =>
        device.createComputePipeline({ label: `sky irradiance ${name} pipeline`, layout: "auto", compute: { module, entryPoint: `cs_irradiance_${name}` } }),
      );
    }
    const [partialsPipeline, totalPipeline] = this.irradiancePipelines;
    const groups = Math.ceil(size / 8);
    const partials = this.asScratch(device.createBuffer({ label: "sky irradiance partial sums", size: groups * groups * this.data.partial_bytes, usage: GPUBufferUsage.STORAGE }));
    const faces = texture.createView({ dimension: "2d-array", baseMipLevel: 0, mipLevelCount: 1, arrayLayerCount: 6 });
    const first = device.createBindGroup({
      layout: partialsPipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: { buffer: this.gridBuffer(size, "sky irradiance grid", true) } },
        { binding: 4, resource: faces },
        { binding: 5, resource: { buffer: partials } },
      ],
    });
    const second = device.createBindGroup({
      layout: totalPipeline.getBindGroupLayout(0),
      entries: [
        { binding: 5, resource: { buffer: partials } },
        { binding: 6, resource: { buffer: this.irradianceBuffer } },
        { binding: 7, resource: { buffer: this.atmosphere?.sunLight ?? this.noSunLight() } },
      ],
    });
    const encoder = device.createCommandEncoder({ label: "sky irradiance encoder" });
    this.dispatch("sky irradiance partials", partialsPipeline, first, groups, encoder);
    this.dispatch("sky irradiance total", totalPipeline, second, 1, encoder);
    device.queue.submit([encoder.finish()]);
  }

  // The sun light of a sky without one (irradiance.py's no_sun): zeros, made once.
  noSunLight() {
    this.noSun ??= this.device.createBuffer({ label: "sky irradiance no sun", size: this.data.sun_light_bytes, usage: GPUBufferUsage.STORAGE });
    return this.noSun;
  }

  // The sky baked by the compute shader of `--bake gpu` (gpu_bake.py).
  async bake(cubemap) {
    const device = this.device;
    const module = await this.computeModule("bake", cubemap.format);
    const texture = this.cubeTexture(cubemap.size, cubemap.format);
    device.pushErrorScope("validation");
    const formats = ["rgba8unorm", "rgba16float", "rgba32float"];
    const pipeline = device.createComputePipeline({
      label: `sky bake pipeline (${cubemap.format}, ${cubemap.quantize})`,
      layout: "auto",
      compute: {
        module,
        entryPoint: "cs_bake",
        constants: {
          truncate: cubemap.quantize === "truncate" ? 1 : 0,
          sun_coverage: cubemap.sun_edge === "coverage" ? 1 : 0,
          texel_kind: formats.indexOf(cubemap.format),
        },
      },
    });
    const values = new ArrayBuffer(32);
    new Float32Array(values, 0, 3).set(cubemap.sun);
    new Uint32Array(values, 16, 1)[0] = cubemap.size;
    const bindGroup = device.createBindGroup({
      label: "sky bake bind group",
      layout: pipeline.getBindGroupLayout(0),
      entries: [
        { binding: 0, resource: { buffer: this.buffer(values, GPUBufferUsage.UNIFORM, "sky bake parameters") } },
        { binding: 9, resource: texture.createView({ dimension: "2d-array", arrayLayerCount: 6 }) },
      ],
    });
    this.dispatch("sky bake", pipeline, bindGroup, Math.ceil(cubemap.size / 8)); // each invocation: six faces
    const error = await device.popErrorScope();
    if (error) throw new PageError(`the sky could not be baked on this browser's GPU: ${error.message}`);
    return texture;
  }

  environmentBindGroup(view, label) {
    return this.device.createBindGroup({
      label: `${label} bind group`,
      layout: this.environmentLayout,
      entries: [
        { binding: 0, resource: view },
        { binding: 1, resource: this.sampler },
      ],
    });
  }

  frameBinding(label) {
    const buffer = this.device.createBuffer({ label: `${label} uniform buffer`, size: this.data.frame_layout.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    const entries = [{ binding: 0, resource: { buffer } }];
    if (this.irradianceBuffer) entries.push({ binding: 1, resource: { buffer: this.irradianceBuffer } });
    const bindGroup = this.device.createBindGroup({ label: `${label} bind group`, layout: this.frameLayout, entries });
    return { buffer, bindGroup };
  }
}

// -- drawing the scene into one colour format --------------------------------------------

class SceneRenderer {
  constructor(shared, format) {
    this.shared = shared;
    this.targetFormat = format; // what the frame is finally drawn into
    // What the scene's passes draw in: the target's format, or float for the output pass.
    this.format = shared.data.scene_format ?? format;
    this.toneMap = shared.data.plan.passes.find((p) => p.output) ?? null;
    this.device = shared.device;
    this.data = shared.data;
    this.samples = this.data.settings.msaa;
    this.pipelines = new Map();
    this.passes = this.data.plan.passes.filter((p) => !p.output);
    if (this.toneMap) this.buildToneMap(this.toneMap);
    const frame = shared.frameBinding("frame");
    this.uniformBuffer = frame.buffer;
    this.frameBindGroup = frame.bindGroup;
    this.instanceBuffer = null;
    if (this.data.scene.spheres.length) {
      this.instanceBuffer = this.device.createBuffer({
        label: "sphere instance buffer",
        size: this.data.instance_layout.size * this.data.scene.spheres.length,
        usage: GPUBufferUsage.VERTEX | GPUBufferUsage.COPY_DST,
      });
    }
    this.probes = this.data.probes.map((p) => this.makeProbe(p));
    this.probesStale = true;
    this.lastMaterials = null;
    this.lastFrame = null;
    this.size = [0, 0];
    for (const pass of this.passes) {
      const state = pass.pipeline_state;
      this.pipeline(pass, state.cull); // the usual ones, now
    }
  }

  pipeline(pass, cull) {
    const state = pass.pipeline_state;
    cull = state.canCull ? cull : "none";
    const key = `${pass.shader.join("+")}|${state.vertex}|${state.fragment}|${state.depthStencil.depthCompare}|${cull}|${JSON.stringify(state.constants)}`;
    let pipeline = this.pipelines.get(key);
    if (!pipeline) {
      const module = this.shared.modules.get(pass.shader.join("+"));
      const layouts = [this.shared.frameLayout];
      if (state.bindsEnvironment) layouts.push(this.shared.environmentLayout);
      pipeline = this.device.createRenderPipeline({
        label: `${pass.pipeline} pipeline`,
        layout: this.device.createPipelineLayout({ bindGroupLayouts: layouts }),
        vertex: { module, entryPoint: state.vertex, buffers: state.buffers },
        primitive: { topology: "triangle-list", cullMode: cull },
        depthStencil: state.depthStencil,
        multisample: { count: this.samples },
        fragment: {
          module,
          entryPoint: state.fragment,
          constants: state.constants,
          targets: [state.blend ? { format: this.format, blend: state.blend } : { format: this.format }],
        },
      });
      this.pipelines.set(key, pipeline);
    }
    return pipeline;
  }

  // The output pass (tonemap.wgsl): the float scene exposed, tone mapped and encoded.
  buildToneMap(pass) {
    const device = this.device;
    const module = this.shared.modules.get(pass.shader.join("+"));
    this.toneLayout = device.createBindGroupLayout({
      label: "tone map bind group layout",
      entries: [{ binding: 0, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: "unfilterable-float" } }],
    });
    const state = pass.pipeline_state;
    this.tonePipeline = device.createRenderPipeline({
      label: pass.pipeline,
      layout: device.createPipelineLayout({ bindGroupLayouts: [this.toneLayout] }),
      vertex: { module, entryPoint: state.vertex, buffers: [] },
      primitive: { topology: "triangle-list" },
      fragment: { module, entryPoint: state.fragment, constants: state.constants, targets: [{ format: this.targetFormat }] },
    });
  }

  attachments(width, height, label) {
    const depth = this.device.createTexture({
      label: `${label} depth texture`,
      size: [width, height],
      format: this.data.settings.depth_format,
      usage: GPUTextureUsage.RENDER_ATTACHMENT,
      sampleCount: this.samples,
    });
    let msaa = null;
    if (this.samples > 1) {
      msaa = this.device
        .createTexture({ label: `${label} multisample colour`, size: [width, height], format: this.format, usage: GPUTextureUsage.RENDER_ATTACHMENT, sampleCount: this.samples })
        .createView();
    }
    return { depth: depth.createView(), msaa, textures: [depth] };
  }

  // A sphere's own cube map (probe.py): six face renders of the scene, at its centre.
  makeProbe(probe) {
    const size = probe.size;
    const texture = this.device.createTexture({
      label: `sphere ${probe.instance} probe cube texture`,
      size: [size, size, 6],
      format: this.format,
      usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING,
    });
    const faces = probe.faces.map((bytes, face) => {
      const binding = this.shared.frameBinding(`sphere ${probe.instance} face ${face}`);
      this.device.queue.writeBuffer(binding.buffer, 0, fromBase64(bytes));
      return { view: texture.createView({ dimension: "2d", baseArrayLayer: face, arrayLayerCount: 1 }), bindGroup: binding.bindGroup };
    });
    const cube = texture.createView({ dimension: "cube", arrayLayerCount: 6 });
    return {
      instance: probe.instance,
      cull: probe.cull,
      faces,
      bindGroup: this.shared.environmentBindGroup(cube, `sphere ${probe.instance} probe`),
      ...this.attachments(size, size, `sphere ${probe.instance} probe`),
    };
  }

  resize(width, height) {
    if (width === this.size[0] && height === this.size[1]) return;
    this.target?.textures.forEach((t) => t.destroy());
    this.target = this.attachments(width, height, "frame");
    if (this.toneMap) {
      this.sceneColour?.destroy();
      this.sceneColour = this.device.createTexture({
        label: "frame scene colour texture (float, before the tone map)",
        size: [width, height],
        format: this.format,
        usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.TEXTURE_BINDING,
      });
      this.toneBindGroup = this.device.createBindGroup({ layout: this.toneLayout, entries: [{ binding: 0, resource: this.sceneColour.createView() }] });
    }
    this.size = [width, height];
  }

  // This frame's uniforms; the materials only when they change.
  update(camera, materials) {
    const [width, height] = this.size;
    const matrices = cameraMatrices(camera, width / Math.max(height, 1));
    const spheres = this.data.scene.spheres;
    this.eyeOutside = outsideSpheres(camera.eye, spheres);
    const frame = packFrame(this.data, matrices, camera.eye, height);
    if (!sameValues(frame, this.lastFrame)) {
      this.device.queue.writeBuffer(this.uniformBuffer, 0, frame);
      this.lastFrame = frame;
    }
    if (this.instanceBuffer) {
      const instances = packInstances(this.data, materials);
      if (!sameValues(instances, this.lastMaterials)) {
        this.device.queue.writeBuffer(this.instanceBuffer, 0, instances);
        this.lastMaterials = instances;
        this.probesStale = true; // what the probes see has changed
      }
    }
  }

  beginPass(encoder, view, attachments, label) {
    const colour = { view, clearValue: [...this.data.clear_colour, 1], loadOp: "clear", storeOp: "store" };
    if (attachments.msaa) Object.assign(colour, { view: attachments.msaa, resolveTarget: view, storeOp: "discard" });
    return encoder.beginRenderPass({
      label,
      colorAttachments: [colour],
      depthStencilAttachment: { view: attachments.depth, depthClearValue: 1, depthLoadOp: "clear", depthStoreOp: "discard" },
    });
  }

  // The plan's passes and draws, by the loop of executor.py: every choice (pipeline,
  // mesh, instances, environment, where it is drawn) is scene.json's, none is made here.
  drawPasses(pass, bindings) {
    const meshes = this.shared.meshes;
    pass.setBindGroup(0, bindings.frame);
    let bound = null;
    for (const planned of this.passes) {
      for (const draw of planned.draws) {
        if (!drawn(draw, bindings.insideProbe)) continue;
        pass.setPipeline(this.pipeline(planned, bindings.cull));
        if (draw.environment !== null && draw.environment !== bound) {
          const environment = draw.environment === "sky" ? bindings.environment : this.probes[Number(draw.environment.split(" ")[1])].bindGroup;
          pass.setBindGroup(1, environment);
          bound = draw.environment;
        }
        if (draw.mesh === "sphere") pass.setVertexBuffer(1, this.instanceBuffer);
        meshes[draw.mesh.replace(" ", "_")].draw(pass, draw.count, draw.first);
      }
    }
  }

  encode(encoder, view) {
    if (this.probes.length && this.probesStale) {
      for (const probe of this.probes) {
        probe.faces.forEach((face, f) => {
          const pass = this.beginPass(encoder, face.view, probe, `probe face ${f} pass`);
          this.drawPasses(pass, { frame: face.bindGroup, environment: this.shared.skyEnvironment, insideProbe: probe.instance, cull: probe.cull });
          pass.end();
        });
      }
      this.probesStale = false;
    }
    const sceneView = this.toneMap ? this.sceneColour.createView() : view;
    const pass = this.beginPass(encoder, sceneView, this.target, "scene pass");
    const cull = this.eyeOutside ? "front" : "none";
    this.drawPasses(pass, { frame: this.frameBindGroup, environment: this.shared.skyEnvironment, insideProbe: null, cull });
    pass.end();
    if (this.toneMap) {
      const tone = encoder.beginRenderPass({ label: "tone map pass", colorAttachments: [{ view, loadOp: "clear", storeOp: "store", clearValue: [0, 0, 0, 1] }] });
      tone.setPipeline(this.tonePipeline);
      tone.setBindGroup(0, this.toneBindGroup);
      tone.draw(3);
      tone.end();
    }
  }
}

// Whether a draw belongs in the frame (insideProbe null) or in the faces of the probe of
// sphere `insideProbe`, which leave that sphere out (executor.drawn).
function drawn(draw, insideProbe) {
  if (draw.where === "outside probes") return insideProbe === null;
  if (draw.where === "inside probes") return insideProbe !== null && draw.first !== insideProbe;
  return draw.where === "everywhere";
}

function sameValues(a, b) {
  if (!b || a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}

// -- reading pixels back ------------------------------------------------------------------

// Copy `size` texels of a 4-byte-texel (or wider) texture into rows without padding.
async function readTexture(device, texture, [width, height, layers], texelBytes) {
  const stride = Math.ceil((width * texelBytes) / 256) * 256;
  const buffer = device.createBuffer({ label: "readback buffer", size: stride * height * layers, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  const encoder = device.createCommandEncoder({ label: "readback encoder" });
  encoder.copyTextureToBuffer({ texture }, { buffer, bytesPerRow: stride, rowsPerImage: height }, [width, height, layers]);
  device.queue.submit([encoder.finish()]);
  // mapAsync waits for the copy (onSubmittedWorkDone is not usable in every browser).
  await buffer.mapAsync(GPUMapMode.READ);
  const padded = new Uint8Array(buffer.getMappedRange());
  const row = width * texelBytes;
  const out = new Uint8Array(row * height * layers);
  for (let r = 0; r < height * layers; r++) out.set(padded.subarray(r * stride, r * stride + row), r * row);
  buffer.unmap();
  buffer.destroy();
  return out;
}

// -- the page --------------------------------------------------------------------------

function checkNumber(value, name, low, high) {
  if (!Number.isInteger(value) || value < low || value > high) throw new RangeError(`${name} must be a whole number in ${low} .. ${high}, not ${value}`);
  return value;
}

// Frames reach the screen through the WebGPU canvas, or, where taking a canvas texture
// breaks the device (see canvasPresents), as a copy into a 2D canvas.
class CanvasPresenter {
  constructor(device, canvas) {
    this.name = "webgpu canvas";
    this.context = canvas.getContext("webgpu");
    // The preferred format without sRGB encoding: bytes are 255 x the formula, as on the desktop.
    this.format = navigator.gpu.getPreferredCanvasFormat().replace("-srgb", "");
    this.context.configure({ device, format: this.format, alphaMode: "opaque" });
  }

  view() {
    return this.context.getCurrentTexture().createView();
  }

  async present() {}
}

class CopyPresenter {
  constructor(device, canvas) {
    this.name = "2d canvas copy";
    this.device = device;
    this.canvas = canvas;
    this.context = canvas.getContext("2d");
    this.format = "rgba8unorm";
    this.texture = null;
  }

  view(width, height) {
    if (!this.texture || this.texture.width !== width || this.texture.height !== height) {
      this.texture?.destroy();
      this.texture = this.device.createTexture({ label: "presented frame", size: [width, height], format: this.format, usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
    }
    return this.texture.createView();
  }

  async present() {
    const { width, height } = this.texture;
    const rgba = await readTexture(this.device, this.texture, [width, height, 1], 4);
    if (this.canvas.width === width && this.canvas.height === height) {
      this.context.putImageData(new ImageData(new Uint8ClampedArray(rgba.buffer), width, height), 0, 0);
    }
  }
}

// Whether a WebGPU canvas can show frames here. Headless Chromium with SwiftShader loses
// every device of the page once a canvas texture is taken (seen with Chromium 156), so a
// throwaway device is asked first, before the page's own exists.
async function canvasPresents() {
  let device;
  try {
    device = await (await navigator.gpu.requestAdapter())?.requestDevice();
  } catch {
    return false; // the page's own request below says what went wrong
  }
  if (!device) return false;
  const canvas = document.createElement("canvas");
  canvas.width = canvas.height = 4;
  const context = canvas.getContext("webgpu");
  context.configure({ device, format: navigator.gpu.getPreferredCanvasFormat(), alphaMode: "opaque" });
  const encoder = device.createCommandEncoder({ label: "canvas check" });
  const view = context.getCurrentTexture().createView();
  encoder.beginRenderPass({ colorAttachments: [{ view, loadOp: "clear", storeOp: "store", clearValue: [0, 0, 0, 1] }] }).end();
  const buffer = device.createBuffer({ size: 4, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
  device.queue.submit([encoder.finish()]);
  await new Promise((resolve) => nextFrame(resolve)); // let the frame be presented
  try {
    await buffer.mapAsync(GPUMapMode.READ);
    return true;
  } catch {
    return false;
  } finally {
    device.destroy();
  }
}

class Page {
  constructor(device, shared, maths, presents) {
    this.device = device;
    this.shared = shared;
    this.data = shared.data;
    this.maths = maths;
    this.canvas = document.getElementById("view");
    this.status = document.getElementById("status");
    // "," and "." only where they move a sun: the atmosphere's.
    document.getElementById("sun-help").hidden = !shared.atmosphere;
    this.presenter = presents ? new CanvasPresenter(device, this.canvas) : new CopyPresenter(device, this.canvas);
    this.format = this.presenter.format;
    this.renderer = new SceneRenderer(shared, this.format);
    this.offscreen = null; // the snapshot's rgba8unorm renderer, made on first use
    this.control = new OrbitControl(maths, this.data.controls);
    this.material = null; // a key's metal for every sphere, or null: the scene's
    this.frames = 0; // frame N shows t = N / 60
    this.paused = false;
    this.drawn = 0;
    this.fps = { since: performance.now(), frames: 0, value: null };
    this.pending = false;
    this.listen();
  }

  time() {
    return this.frames / this.data.clock.frames_per_second;
  }

  animated() {
    return this.maths.animated(this.material, this.paused);
  }

  // Ask for a frame; an animated scene keeps asking, a still one draws on demand.
  // One frame is in flight at a time; a request during it draws once more after it.
  requestDraw() {
    if (failed) return;
    if (this.pending) {
      this.again = true;
      return;
    }
    this.pending = true;
    this.again = false;
    nextFrame(async () => {
      try {
        await this.draw();
      } catch (error) {
        fail(error);
        return;
      }
      this.pending = false;
      if (this.again || this.animated()) this.requestDraw();
    });
  }

  async draw() {
    const [width, height] = [this.canvas.width, this.canvas.height];
    if (width < 1 || height < 1) return;
    const time = this.time();
    const camera = this.control.camera(time);
    this.renderer.resize(width, height);
    this.renderer.update(camera, this.maths.sphereMaterials(time, this.material));
    const encoder = this.device.createCommandEncoder({ label: "frame encoder" });
    this.renderer.encode(encoder, this.presenter.view(width, height));
    this.device.queue.submit([encoder.finish()]);
    await this.presenter.present();
    this.drawn += 1;
    if (!this.paused) this.frames += 1; // the window's clock: every drawn frame counts
    this.showStatus();
  }

  showStatus() {
    const now = performance.now();
    this.fps.frames += 1;
    if (now - this.fps.since >= 1000) {
      this.fps.value = (1000 * this.fps.frames) / (now - this.fps.since);
      this.fps = { since: now, frames: 0, value: this.fps.value };
    }
    const metal = this.material ?? "scene metals";
    let rate = this.fps.value === null ? "…" : `${this.fps.value.toFixed(0)} fps`;
    if (this.paused) rate = "paused";
    else if (!this.animated()) rate = "still (drawn on demand)";
    const sun = this.shared.atmosphere ? ` · sun ${this.shared.atmosphere.elevation}°` : "";
    this.status.textContent = `wgpu-skybox · ${rate} · ${metal}${sun} · ${this.canvas.width}×${this.canvas.height}`;
  }

  listen() {
    const limit = this.device.limits.maxTextureDimension2D;
    // The canvas follows its CSS size in device pixels (the device pixel ratio included).
    let last = null;
    const fit = (entry = last) => {
      last = entry;
      const ratio = window.devicePixelRatio || 1;
      let width = Math.round(entry.contentRect.width * ratio);
      let height = Math.round(entry.contentRect.height * ratio);
      // The exact device-pixel size where the browser gives one that agrees up to
      // rounding (Chromium's emulated pixel ratios report CSS pixels there).
      const box = entry.devicePixelContentBoxSize?.[0];
      if (box && Math.abs(box.inlineSize - width) <= 1 && Math.abs(box.blockSize - height) <= 1) {
        [width, height] = [box.inlineSize, box.blockSize];
      }
      this.canvas.width = Math.max(1, Math.min(limit, width));
      this.canvas.height = Math.max(1, Math.min(limit, height));
      this.requestDraw();
    };
    new ResizeObserver((entries) => fit(entries[entries.length - 1])).observe(this.canvas);
    // A new pixel ratio with the same CSS size (zoom, another screen) resizes nothing.
    const watchRatio = () => {
      matchMedia(`(resolution: ${window.devicePixelRatio}dppx)`).addEventListener(
        "change",
        () => {
          if (last) fit();
          watchRatio();
        },
        { once: true },
      );
    };
    watchRatio();

    window.addEventListener("keydown", (event) => {
      // The key map is controls.py's, from scene.json.
      const action = this.data.controls.keys[event.key.length === 1 ? event.key.toLowerCase() : event.key] ?? "";
      if (action.startsWith("metal ")) this.material = action.slice("metal ".length);
      else if (action === "pause") this.paused = !this.paused;
      else if (action === "reset camera") this.control.reset();
      else if (action === "hide status") document.body.classList.toggle("quiet");
      else if (action.startsWith("sun ") && this.shared.atmosphere) {
        // One move after another: each key's bake starts from the last one's sun.
        this.sunMoves = (this.sunMoves ?? Promise.resolve()).then(async () => {
          if (!(await this.shared.moveSun(action))) return;
          // What the probes see has changed: each renderer draws its probes' faces again.
          for (const renderer of [this.renderer, this.offscreen]) if (renderer) renderer.probesStale = true;
          this.showStatus();
          this.requestDraw();
        }).catch(fail);
      } else return;
      event.preventDefault();
      this.showStatus();
      this.requestDraw();
    });

    let dragFrom = null;
    this.canvas.addEventListener("pointerdown", (event) => {
      if (event.button !== 0) return;
      dragFrom = [event.clientX, event.clientY];
      this.canvas.setPointerCapture(event.pointerId);
      this.canvas.classList.add("dragging");
    });
    const endDrag = () => {
      dragFrom = null;
      this.canvas.classList.remove("dragging");
    };
    this.canvas.addEventListener("pointerup", endDrag);
    this.canvas.addEventListener("pointercancel", endDrag);
    this.canvas.addEventListener("pointermove", (event) => {
      if (dragFrom === null) return;
      const [dx, dy] = [event.clientX - dragFrom[0], event.clientY - dragFrom[1]];
      dragFrom = [event.clientX, event.clientY];
      this.control.drag(dx, dy, this.control.camera(this.time()));
      this.requestDraw();
    });
    this.canvas.addEventListener(
      "wheel",
      (event) => {
        event.preventDefault();
        // Lines and pages as pixels: one notch is 100 units either way.
        const scale = [1, 100 / 3, 100 * 3][event.deltaMode] ?? 1;
        this.control.wheel(event.deltaY * scale);
        this.requestDraw();
      },
      { passive: false },
    );
  }

  // What the page draws at `frame` (or now): the camera's matrices and the metals.
  state(frame = null, aspect = null) {
    const time = frame === null ? this.time() : checkNumber(frame, "frame", 0, 2 ** 31 - 1) / this.data.clock.frames_per_second;
    const camera = frame === null ? this.control.camera(time) : this.maths.cameraAt(time);
    aspect ??= this.renderer.size[1] ? this.renderer.size[0] / this.renderer.size[1] : 4 / 3;
    return {
      frame: frame ?? this.frames,
      time,
      eye: camera.eye,
      target: camera.target,
      aspect,
      ...cameraMatrices(camera, aspect),
      materials: this.maths.sphereMaterials(time, frame === null ? this.material : null),
      material: this.material,
      paused: this.paused,
      animated: this.animated(),
      drawn: this.drawn,
      canvas: [this.canvas.width, this.canvas.height],
      sunElevation: this.shared.atmosphere?.elevation ?? null,
    };
  }

  // Frame `frame` of the scene (its own camera and metals) rendered offscreen.
  async snapshot({ frame = 0, width = 640, height = 480 } = {}) {
    const limit = this.device.limits.maxTextureDimension2D;
    checkNumber(frame, "frame", 0, 2 ** 31 - 1);
    checkNumber(width, "width", 1, limit);
    checkNumber(height, "height", 1, limit);
    this.offscreen ??= new SceneRenderer(this.shared, "rgba8unorm");
    const time = frame / this.data.clock.frames_per_second;
    const texture = this.device.createTexture({ label: "snapshot colour", size: [width, height], format: "rgba8unorm", usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
    this.offscreen.resize(width, height);
    this.offscreen.update(this.maths.cameraAt(time), this.maths.sphereMaterials(time));
    const encoder = this.device.createCommandEncoder({ label: "snapshot encoder" });
    this.offscreen.encode(encoder, texture.createView());
    this.device.queue.submit([encoder.finish()]);
    const rgba = await readTexture(this.device, texture, [width, height, 1], 4);
    texture.destroy();
    return { width, height, rgba: toBase64(rgba) };
  }

  // The baked sky's six faces as the GPU holds them (layers +X, -X, +Y, -Y, +Z, -Z).
  async faces() {
    const cubemap = this.data.plan.cubemap;
    if (!cubemap) throw new Error("this scene has no cube map");
    const bytes = await readTexture(this.device, this.shared.cube, [cubemap.size, cubemap.size, 6], this.data.texel_bytes[cubemap.format]);
    return { size: cubemap.size, format: cubemap.format, data: toBase64(bytes) };
  }
}

// The textures and buffers the page holds: made minus destroyed, counted where the device
// makes them (window.skybox.resources()), so a sun move can be seen to free what it replaces.
function countResources(device) {
  const live = { textures: 0, buffers: 0 };
  for (const [method, kind] of [
    ["createTexture", "textures"],
    ["createBuffer", "buffers"],
  ]) {
    const make = device[method].bind(device);
    device[method] = (descriptor) => {
      const made = make(descriptor);
      live[kind] += 1;
      const destroy = made.destroy.bind(made);
      let destroyed = false;
      made.destroy = () => {
        if (!destroyed) live[kind] -= 1;
        destroyed = true;
        destroy();
      };
      return made;
    };
  }
  return live;
}

async function fetchText(name) {
  const response = await fetch(name, { cache: "no-store" });
  if (!response.ok) throw new PageError(`${name} could not be loaded (HTTP ${response.status}): serve the whole folder that 'wgpu-skybox web' wrote`);
  return response.text();
}

async function start() {
  if (!navigator.gpu) {
    throw new PageError(
      "This browser has no WebGPU. Open the page in a browser that has it: a current Chrome or Edge, " +
        "Firefox 141 or later on Windows, or Safari 26; on Linux, Chrome may need " +
        "chrome://flags/#enable-unsafe-webgpu. The page must come from http://127.0.0.1, localhost or https.",
    );
  }
  let data;
  try {
    data = JSON.parse(await fetchText("scene.json"));
  } catch (error) {
    throw error instanceof PageError ? error : new PageError(`scene.json is not valid JSON (${error.message}): write the site again with 'wgpu-skybox web'`);
  }
  if (data.format !== 1) throw new PageError(`scene.json has format ${data.format}, this page reads format 1: write the site again with 'wgpu-skybox web'`);
  const presents = await canvasPresents();
  // A busy machine's GPU process can answer the first request with no adapter (seen
  // with software adapters under load): ask again before saying there is none.
  let adapter = null;
  for (let attempt = 0; attempt < 4 && !adapter; attempt++) {
    if (attempt) await new Promise((resolve) => setTimeout(resolve, 250 * attempt));
    adapter = await navigator.gpu.requestAdapter();
  }
  if (!adapter) {
    throw new PageError(
      "WebGPU is present, but the browser found no GPU adapter for it (it may be switched off or the GPU unsupported). " +
        "Check chrome://gpu, enable hardware acceleration, or try another browser.",
    );
  }
  const wanted = data.plan.cubemap?.format === "rgba32float" && adapter.features.has("float32-filterable") ? ["float32-filterable"] : [];
  let device;
  try {
    device = await adapter.requestDevice({ requiredFeatures: wanted });
  } catch (error) {
    throw new PageError(`the WebGPU device could not be created (${error.message}): close other GPU-heavy tabs and reload`);
  }
  const live = countResources(device);
  device.lost.then((info) => {
    if (info.reason !== "destroyed") fail(new PageError(`the WebGPU device was lost (${info.message}): reload the page`));
  });
  device.addEventListener("uncapturederror", (event) => fail(new PageError(`WebGPU reported an error: ${event.error.message}`)));

  const compute = ["sky", "cube_grid", "bake", "storage_out", "equirect", "prefilter", "irradiance"];
  const atmosphere = data.plan.cubemap?.atmosphere?.passes ?? [];
  const names = new Set([...compute, ...data.plan.passes.flatMap((p) => p.shader), ...atmosphere.flatMap((p) => p.shader)]);
  const sources = {};
  await Promise.all([...names].map(async (name) => (sources[name] = await fetchText(`shaders/${name}.wgsl`))));

  device.pushErrorScope("validation");
  const shared = await Shared.create(device, data, sources);
  const maths = new SceneMaths(data);
  const page = new Page(device, shared, maths, presents);
  const error = await device.popErrorScope();
  if (error) throw new PageError(`WebGPU refused the scene's pipelines: ${error.message}`);

  api.state = (frame = null, aspect = null) => page.state(frame, aspect);
  api.snapshot = (options) => page.snapshot(options);
  api.faces = () => page.faces();
  api.resources = () => ({ ...live });
  api.scene = data;
  page.requestDraw();
  const info = adapter.info ?? {};
  const adapterName = [info.vendor, info.architecture, info.description].filter(Boolean).join(" ");
  readyResolve({ adapter: adapterName, format: page.format, presentation: page.presenter.name });
}

start().catch(fail);
