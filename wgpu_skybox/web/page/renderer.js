// Drawing the scene into one colour format (gpu/renderer.py): its pipelines, attachments,
// the probes' cubes, the uniforms of a frame, and the plan's passes and draws run by the
// loop of gpu/executor.py (drawPasses), then the tone map where the plan has one.

import { cameraMatrices } from "./maths.js";
import { fromBase64, packFrame, packInstances, packToneMap } from "./packing.js";
import { drawn, outsideSpheres } from "./scene.js";

export class SceneRenderer {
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

  // The output pass (tonemap.wgsl): the float scene exposed, tone mapped and encoded;
  // under auto_exposure it reads the sky's irradiance too (executor.py's OutputPass).
  buildToneMap(pass) {
    const device = this.device;
    const module = this.shared.modules.get(pass.shader.join("+"));
    const state = pass.pipeline_state;
    this.toneIrradiance = state.constants.auto_exposure ? this.shared.irradianceBuffer : null;
    const entries = [{ binding: 0, visibility: GPUShaderStage.FRAGMENT, texture: { sampleType: "unfilterable-float" } }];
    if (this.toneIrradiance) entries.push({ binding: 1, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "read-only-storage" } });
    // The frame's key, which the dither hashes; a float target rounds nothing: no dither.
    entries.push({ binding: 2, visibility: GPUShaderStage.FRAGMENT, buffer: { type: "uniform" } });
    this.toneFrame = device.createBuffer({ label: "tone map frame uniform buffer", size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    this.lastToneFrame = null;
    const constants = { ...state.constants };
    if (this.targetFormat === "rgba16float") for (const name of ["dither", "downsample"]) delete constants[name];
    this.toneLayout = device.createBindGroupLayout({ label: "tone map bind group layout", entries });
    this.tonePipeline = device.createRenderPipeline({
      label: pass.pipeline,
      layout: device.createPipelineLayout({ bindGroupLayouts: [this.toneLayout] }),
      vertex: { module, entryPoint: state.vertex, buffers: [] },
      primitive: { topology: "triangle-list" },
      fragment: { module, entryPoint: state.fragment, constants, targets: [{ format: this.targetFormat }] },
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
      bindGroup: this.shared.environmentBindGroup(cube, `sphere ${probe.instance} probe`, true),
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
      const entries = [{ binding: 0, resource: this.sceneColour.createView() }];
      if (this.toneIrradiance) entries.push({ binding: 1, resource: { buffer: this.toneIrradiance } });
      entries.push({ binding: 2, resource: { buffer: this.toneFrame } });
      this.toneBindGroup = this.device.createBindGroup({ layout: this.toneLayout, entries });
    }
    this.size = [width, height];
  }

  // This frame's uniforms (at `time`); the materials only when they change.
  update(camera, materials, time) {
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
    if (this.toneMap) {
      const key = packToneMap(time, this.data.plan.static);
      if (!sameValues(key, this.lastToneFrame)) {
        this.device.queue.writeBuffer(this.toneFrame, 0, key);
        this.lastToneFrame = key;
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

function sameValues(a, b) {
  if (!b || a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}
