// The device's helpers every part of the page uses: checked shader modules, meshes, reading
// a texture back, and the count of live textures and buffers.

import { PageError } from "./errors.js";
import { fromBase64 } from "./packing.js";

export async function checkedModule(device, label, code) {
  const module = device.createShaderModule({ label, code });
  const info = await module.getCompilationInfo();
  const errors = info.messages.filter((m) => m.type === "error");
  if (errors.length) {
    const lines = errors.map((m) => `line ${m.lineNum}: ${m.message}`).join("\n");
    throw new PageError(`the shader "${label}" does not compile on this browser's WebGPU:\n${lines}`);
  }
  return module;
}

export class Mesh {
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

// The label of the buffers a texture is read back through: each lives only while one read
// waits for the GPU, so the count below keeps them apart from what the page holds.
const READBACK = "readback buffer";

// Copy `size` texels of a 4-byte-texel (or wider) texture into rows without padding.
export async function readTexture(device, texture, [width, height, layers], texelBytes) {
  const stride = Math.ceil((width * texelBytes) / 256) * 256;
  const buffer = device.createBuffer({ label: READBACK, size: stride * height * layers, usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST });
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

// The textures and buffers the page holds: made minus destroyed, counted where the device
// makes them (window.skybox.resources()), so a sun move can be seen to free what it replaces.
// Readback buffers in flight are counted apart: a frame copied to a 2D canvas holds one for
// most of its time, so whether a read of the count saw one was a matter of timing.
export function countResources(device) {
  const live = { textures: 0, buffers: 0, readbacks: 0 };
  for (const [method, kind] of [
    ["createTexture", "textures"],
    ["createBuffer", "buffers"],
  ]) {
    const make = device[method].bind(device);
    device[method] = (descriptor) => {
      const made = make(descriptor);
      const counted = descriptor.label === READBACK ? "readbacks" : kind;
      live[counted] += 1;
      const destroy = made.destroy.bind(made);
      let destroyed = false;
      made.destroy = () => {
        if (!destroyed) live[counted] -= 1;
        destroyed = true;
        destroy();
      };
      return made;
    };
  }
  return live;
}
