// The sky's cube on the browser's GPU, as gpu/sky_cube.py makes it: baked (gpu/sky_bake.py),
// uploaded from the site's texels, converted from its panorama, or the atmosphere's
// (gpu/atmosphere_bake.py); then its GGX mips and its irradiance where the plan asks.

import { PageError, fetchSiteFile } from "./errors.js";
import { mipSize, steppedElevation, sunDirection } from "./maths.js";
import { fromBase64 } from "./packing.js";
import { checkedModule } from "./gpu.js";

export class SkyCube {
  constructor(device, data, sources, irradianceBuffer) {
    this.device = device;
    this.data = data;
    this.sources = sources;
    this.irradianceBuffer = irradianceBuffer;
    this.atmosphere = null;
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
      const code = pass.shader.map((name) => (name === "storage_out" ? this.storageOut(cubemap.format) : sources[name])).join("\n");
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
  // The new cube and elevation, or null where the sun is at its limit already.
  async moveSun(action) {
    const sky = this.atmosphere;
    const elevation = steppedElevation(sky.elevation, action, this.data.controls.sun_step);
    if (elevation === sky.elevation) return null;
    const sun = new Float32Array(sky.block.buffer.slice(0));
    sun.set(sunDirection(elevation, sky.azimuth), this.data.atmosphere.sun_offset);
    this.device.queue.writeBuffer(sky.parameters, 0, sun);
    this.runAtmosphere(sky.passes.filter(({ pass }) => pass.sun));
    return { cube: await this.derived(sky.cubemap, sky.levelZero), elevation };
  }

  // WGSL names a storage texture's format in its type: the loader puts it in place of
  // TEXEL_FORMAT in storage_out.wgsl, as wgsl.compute_source does.
  storageOut(format) {
    return this.sources.storage_out.replaceAll("TEXEL_FORMAT", format);
  }

  async computeModule(shader, format) {
    const { sources } = this;
    const code = [sources.sky, sources.cube_grid, this.storageOut(format), sources[shader]].join("\n");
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
    const response = await fetchSiteFile(images.file);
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
      const n = mipSize(texture.width, level);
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
      const n = mipSize(cubemap.size, level);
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
}
