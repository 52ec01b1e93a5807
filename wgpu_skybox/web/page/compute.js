// The sky's cube on the browser's GPU: the plan's build (plan/compute.py) run as it is,
// step after step, as gpu/compute.py runs it: uploads of the site's texels, compute
// passes, copies into the sRGB format. Nothing here knows which sky it builds.

import { fetchSiteFile, PageError } from "./errors.js";
import { mipSize, sunDirection } from "./maths.js";
import { stepsReading, uniformWords } from "./packing.js";
import { checkedModule } from "./gpu.js";

export class SkyCube {
  constructor(device, data, sources, irradianceBuffer) {
    this.device = device;
    this.data = data;
    this.sources = sources;
    this.build = data.plan.cubemap.build;
    this.made = irradianceBuffer ? { irradiance: irradianceBuffer } : {};
  }

  // The atmosphere's model (its sun: the plan's, the one copy of it), or null.
  get atmosphere() {
    return this.data.plan.cubemap.atmosphere?.model ?? null;
  }

  resource(name) {
    return this.build.resources.find((r) => r.name === name);
  }

  // Every resource made once, every pass compiled once, every step run: the sampled cube.
  async makeCube() {
    const written = new Set(this.build.steps.flatMap((s) => (s.step === "compute" ? s.bindings.filter((b) => b.view === "storage").map((b) => b.resource) : [])));
    for (const r of this.build.resources) this.made[r.name] ??= this.make(r, written.has(r.name));
    this.passes = {};
    for (const step of this.build.steps.filter((s) => s.step === "compute")) {
      const code = step.shader.map((name) => (name === "storage_out" ? this.sources.storage_out.replaceAll("TEXEL_FORMAT", step.storage_format) : this.sources[name])).join("\n");
      const module = await checkedModule(this.device, `${step.name} shader`, code);
      const pipeline = this.device.createComputePipeline({ label: `${step.name} pipeline`, layout: "auto", compute: { module, entryPoint: step.entry, constants: Object.fromEntries(step.constants) } });
      const entries = step.bindings.map((b) => ({ binding: b.binding, resource: this.view(b) }));
      this.passes[step.name] = { pipeline, bindGroup: this.device.createBindGroup({ label: `${step.name} bind group`, layout: pipeline.getBindGroupLayout(0), entries }) };
    }
    await this.run(this.build.steps.map((s) => s.name));
    return this.made[this.build.sampled];
  }

  make(r, stored) {
    const { device } = this;
    if (r.kind === "cube" || r.kind === "texture") {
      const usage = GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST | GPUTextureUsage.COPY_SRC | (stored ? GPUTextureUsage.STORAGE_BINDING : 0);
      const size = r.kind === "cube" ? [r.size[0], r.size[0], 6] : [...r.size, 1];
      return device.createTexture({ label: r.name, size, format: r.format, mipLevelCount: r.mip_levels, usage });
    }
    if (r.kind === "uniform") {
      const buffer = device.createBuffer({ label: r.name, size: 4 * r.floats.length, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(buffer, 0, uniformWords(r));
      return buffer;
    }
    if (r.kind === "buffer") return device.createBuffer({ label: r.name, size: r.bytes, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC });
    return device.createSampler({ label: r.name, magFilter: "linear", minFilter: "linear", addressModeU: r.around, addressModeV: "clamp-to-edge", addressModeW: "clamp-to-edge" });
  }

  view(b) {
    const made = this.made[b.resource];
    if (["uniform", "buffer in", "buffer out"].includes(b.view)) return { buffer: made };
    if (b.view === "sampler" || this.resource(b.resource).kind === "texture") return b.view === "sampler" ? made : made.createView();
    if (b.view === "cube mips") return made.createView({ dimension: "cube", arrayLayerCount: 6 });
    const level = { baseMipLevel: b.level, mipLevelCount: 1, arrayLayerCount: 6 };
    return made.createView({ dimension: b.view === "cube" ? "cube" : "2d-array", ...level });
  }

  // The named steps, in the build's order, in one submission (uploads first written).
  async run(names) {
    const encoder = this.device.createCommandEncoder({ label: "sky build" });
    for (const step of this.build.steps.filter((s) => names.includes(s.name))) {
      if (step.step === "upload") await this.upload(step);
      else if (step.step === "copy") {
        const [source, target] = [this.made[step.source], this.made[step.target]];
        for (const level of step.levels) {
          const n = mipSize(source.width, level);
          encoder.copyTextureToTexture({ texture: source, mipLevel: level }, { texture: target, mipLevel: level }, [n, n, 6]);
        }
      } else {
        const { pipeline, bindGroup } = this.passes[step.name];
        const compute = encoder.beginComputePass({ label: step.name });
        compute.setPipeline(pipeline);
        compute.setBindGroup(0, bindGroup);
        compute.dispatchWorkgroups(...step.workgroups);
        compute.end();
      }
    }
    this.device.queue.submit([encoder.finish()]);
  }

  // The site's texels (site.py: what skies.images.image_texels reads) into level 0.
  async upload(step) {
    const texels = this.data.sky_texels;
    const bytes = new Uint8Array(await (await fetchSiteFile(texels.file, this.data.base)).arrayBuffer());
    const expected = texels.width * texels.height * texels.layers * this.data.texel_bytes[texels.format];
    if (bytes.length !== expected) throw new PageError(`${texels.file} holds ${bytes.length} bytes, not ${expected}: write the site again with 'wgpu-skybox web'`);
    const texture = this.made[step.target];
    const row = texels.width * this.data.texel_bytes[texels.format];
    this.device.queue.writeTexture({ texture }, bytes, { bytesPerRow: row, rowsPerImage: texels.height }, [texels.width, texels.height, texels.layers]);
  }

  // The sun moved to ``elevation`` and ``azimuth`` (degrees): the plan's sun moved, the
  // atmosphere's parameters written again, and the steps that read them (and what those
  // rewrite) run again, into the same textures.
  async moveSunTo(elevation, azimuth = this.atmosphere.sun_azimuth) {
    const model = this.atmosphere;
    const name = "atmosphere parameters";
    const parameters = this.resource(name);
    const sun = sunDirection(elevation, azimuth);
    const floats = [...parameters.floats];
    floats.splice(this.data.atmosphere.sun_offset, 3, ...sun);
    parameters.floats = floats;
    this.device.queue.writeBuffer(this.made[name], 0, uniformWords(parameters));
    await this.run(stepsReading(this.build.steps, [name]));
    await this.device.queue.onSubmittedWorkDone();
    // The sky is there: the plan's data now says the new sun, the model's and the
    // frame's (scene.sun), in the task that shows it.
    model.sun_elevation = elevation;
    model.sun_azimuth = azimuth;
    this.data.scene.sun = sun;
  }
}
