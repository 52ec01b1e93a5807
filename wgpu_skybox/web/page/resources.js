// What every drawing of the scene shares (gpu/resources.py): the shader modules, the
// meshes, the frame's and the environment's bind group layouts, the sampler, the sky's
// cube (compute.js) and its irradiance; and the atmosphere's sun moves.

import { PageError } from "./errors.js";
import { checkedModule, Mesh } from "./gpu.js";
import { SkyCube } from "./compute.js";

export class Shared {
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
    this.sky = null;
  }

  // The atmosphere's model (its sun, the plan's), or null for another sky.
  get atmosphere() {
    return this.sky?.atmosphere ?? null;
  }

  async build(sources) {
    const { device, data } = this;
    const source = (files) => files.map((name) => sources[name]).join("\n");
    for (const pass of data.plan.passes) {
      const key = pass.shader.join("+");
      if (!this.modules.has(key)) this.modules.set(key, await checkedModule(device, `${pass.pipeline} shader`, source(pass.shader)));
    }
    const frameEntries = [{ binding: 0, visibility: GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT, buffer: { type: "uniform" } }];
    // The sky's irradiance (nine harmonics), only for a scene with diffuse surfaces.
    this.irradianceBuffer = null;
    if (data.plan.cubemap?.irradiance) {
      this.irradianceBuffer = device.createBuffer({ label: "sky irradiance harmonics", size: this.data.irradiance_bytes, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
      frameEntries.push({ binding: 1, visibility: GPUShaderStage.VERTEX | GPUShaderStage.FRAGMENT, buffer: { type: "read-only-storage" } });
    }
    // The spheres' centres and radii, for their shadows where the plan has them.
    this.shadowBuffer = null;
    if (data.plan.shadows) {
      const spheres = new Float32Array(data.scene.spheres.flatMap((s) => [...s.center, s.radius]));
      this.shadowBuffer = device.createBuffer({ label: "sphere shadow buffer", size: spheres.byteLength, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(this.shadowBuffer, 0, spheres);
      frameEntries.push({ binding: 2, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "read-only-storage" } });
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
          // What the plan binds beside the cube: the radiance chain, the DFG table.
          ...data.plan.environment_beside.map(([binding, , dimension]) => ({ binding, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: filterable ? "float" : "unfilterable-float", viewDimension: dimension } })),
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
      this.sky = new SkyCube(device, data, sources, this.irradianceBuffer);
      this.cube = await this.sky.makeCube();
      await device.queue.onSubmittedWorkDone();
      const error = await device.popErrorScope();
      if (error) throw new PageError(`the sky could not be made on this browser's GPU: ${error.message}`);
      this.bindSky();
    }
  }

  bindSky() {
    this.skyEnvironment = this.environmentBindGroup(this.cube.createView({ dimension: "cube", arrayLayerCount: 6 }), "sky environment");
  }

  // The atmosphere's sun moved to ``elevation`` and ``azimuth`` degrees: its steps that
  // read the sun run again (compute.js).
  moveSunTo(elevation, azimuth) {
    return this.sky.moveSunTo(elevation, azimuth);
  }

  // A probe's cube (own) binds itself in the radiance chain's place: its shaders read none.
  environmentBindGroup(view, label, own = false) {
    const beside = this.data.plan.environment_beside.map(([binding, name, dimension]) => {
      const texture = this.sky.made[name];
      const resource = own && dimension === "cube" ? view : texture.createView(dimension === "cube" ? { dimension, arrayLayerCount: 6 } : {});
      return { binding, resource };
    });
    return this.device.createBindGroup({
      label: `${label} bind group`,
      layout: this.environmentLayout,
      entries: [{ binding: 0, resource: view }, { binding: 1, resource: this.sampler }, ...beside],
    });
  }

  frameBinding(label) {
    const buffer = this.device.createBuffer({ label: `${label} uniform buffer`, size: this.data.frame_layout.size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    const entries = [{ binding: 0, resource: { buffer } }];
    if (this.irradianceBuffer) entries.push({ binding: 1, resource: { buffer: this.irradianceBuffer } });
    if (this.shadowBuffer) entries.push({ binding: 2, resource: { buffer: this.shadowBuffer } });
    const bindGroup = this.device.createBindGroup({ label: `${label} bind group`, layout: this.frameLayout, entries });
    return { buffer, bindGroup };
  }
}
