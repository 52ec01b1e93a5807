// What only a browser does: frames on the canvas (or copied into a 2D one), the clock
// and the status line, keys, pointer and wheel, snapshots and the sky's faces read back.
// A failure goes to the page's onError (mount.js): the generated page shows it.

import { PageError, checkNumber } from "./errors.js";
import { OrbitControl, cameraAt, cameraMatrices, steppedElevation, sunOnPath } from "./maths.js";
import { toBase64 } from "./packing.js";
import { readTexture } from "./gpu.js";
import { SceneRenderer } from "./renderer.js";
import { animated, sphereMaterials } from "./scene.js";

// requestAnimationFrame, but a browser that never runs it (seen in headed Chromium
// without a usable GPU compositor) gets a message instead of "starting…" for ever.
// A hidden tab runs no frames either, rightly: the wait starts again while it is hidden.
const FRAME_WAIT_MS = 10000;
function nextFrame(callback, onError) {
  let timer = null;
  const arm = () => {
    timer = setTimeout(() => {
      if (document.visibilityState !== "visible") return arm();
      onError(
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
export async function canvasPresents(onError) {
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
  await new Promise((resolve) => nextFrame(resolve, onError)); // let the frame be presented
  try {
    await buffer.mapAsync(GPUMapMode.READ);
    return true;
  } catch {
    return false;
  } finally {
    device.destroy();
  }
}

export class Page {
  // options (mount.js): canvas, status, sunHelp, keys, onError, onHideStatus.
  constructor(device, shared, presents, options) {
    this.device = device;
    this.shared = shared;
    this.data = shared.data;
    this.options = options;
    this.canvas = options.canvas;
    this.status = options.status ?? null;
    this.failed = false;
    // "," and "." only where they move a sun: the atmosphere's.
    if (options.sunHelp) options.sunHelp.hidden = !shared.atmosphere;
    this.presenter = presents ? new CanvasPresenter(device, this.canvas) : new CopyPresenter(device, this.canvas);
    this.format = this.presenter.format;
    this.renderer = new SceneRenderer(shared, this.format);
    this.offscreen = null; // the snapshot's rgba8unorm renderer, made on first use
    this.control = new OrbitControl(this.data.scene.camera, this.data.controls);
    this.material = null; // a key's metal for every sphere, or null: the scene's
    this.frames = 0; // frame N shows t = N / 60
    this.paused = false;
    this.drawn = 0;
    this.fps = { since: performance.now(), frames: 0, value: null };
    this.pending = false;
    this.listen();
  }

  // The time of `frame` (checked: the API's callers give it), or of the page's clock.
  time(frame = null) {
    if (frame !== null) checkNumber(frame, "frame", 0, 2 ** 31 - 1);
    return (frame ?? this.frames) / this.data.clock.frames_per_second;
  }

  fail(error) {
    if (this.failed) return;
    this.failed = true;
    this.options.onError(error);
  }

  // Stop drawing and listening, and release the device (the page around stays).
  destroy() {
    this.failed = true;
    this.observer.disconnect();
    this.keys.removeEventListener("keydown", this.onKey);
    this.device.destroy();
  }

  animated() {
    return animated(this.data, this.material, this.paused);
  }

  // Ask for a frame; an animated scene keeps asking, a still one draws on demand.
  // One frame is in flight at a time; a request during it draws once more after it.
  requestDraw() {
    if (this.failed) return;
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
        this.fail(error);
        return;
      }
      this.pending = false;
      if (this.again || this.animated()) this.requestDraw();
    }, (error) => this.fail(error));
  }

  async draw() {
    const [width, height] = [this.canvas.width, this.canvas.height];
    if (width < 1 || height < 1) return;
    const time = this.time();
    await this.followSun(time);
    const camera = this.control.camera(time);
    this.renderer.resize(width, height);
    this.renderer.update(camera, sphereMaterials(this.data, time, this.material), time);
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
    let sun = this.shared.atmosphere ? ` · sun ${this.shared.atmosphere.sun_elevation}°` : "";
    if (this.sunMoving) sun += ` · sky: updating to ${this.sunAsked}°`;
    if (this.status) this.status.textContent = `wgpu-skybox · ${rate} · ${metal}${sun} · ${this.canvas.width}×${this.canvas.height}`;
  }

  // A sun on its path (plan.sun_path) put where it is at `time`, until a key moves it.
  followSun(time) {
    const path = this.data.plan.sun_path;
    if (!path || this.sunByHand) return Promise.resolve();
    return this.moveSky(...sunOnPath(path, time));
  }

  // The sky made again for a moved sun (its steps that read the sun, compute.js), one
  // move after another: a snapshot's frame draws with its own sun, whatever the live
  // frames ask in between.
  moveSky(elevation, azimuth) {
    const move = (this.skyQueue ?? Promise.resolve()).then(async () => {
      const model = this.shared.atmosphere;
      if (elevation === model.sun_elevation && (azimuth ?? model.sun_azimuth) === model.sun_azimuth) return;
      await this.shared.moveSunTo(elevation, azimuth);
      this.skyMoves = (this.skyMoves ?? 0) + 1;
      // What the probes see has changed: each renderer draws its probes' faces again.
      for (const renderer of [this.renderer, this.offscreen]) if (renderer) renderer.probesStale = true;
    });
    this.skyQueue = move.catch(() => {}); // a failed move is its caller's to report
    return move;
  }

  // A sun key: the sun asked a step further from the last asked (the first from where
  // it is, off its path if it had one). Presses that come while the sky is updating
  // merge: when it is done, one move to the last sun asked.
  askSun(action) {
    const model = this.shared.atmosphere;
    const from = this.sunByHand ? this.sunAsked : model.sun_elevation;
    this.sunByHand = true;
    this.sunAsked = steppedElevation(from, action, this.data.controls.sun_step);
    if (this.sunMoving) return;
    this.sunMoving = (async () => {
      while (this.sunAsked !== model.sun_elevation) {
        this.showStatus();
        await this.moveSky(this.sunAsked);
        this.requestDraw();
      }
    })()
      .catch((error) => this.fail(error))
      .finally(() => {
        this.sunMoving = null;
        this.showStatus();
      });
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
    this.observer = new ResizeObserver((entries) => fit(entries[entries.length - 1]));
    this.observer.observe(this.canvas);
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

    // The keys: the whole window's on the generated page; an embedded canvas's own (it
    // takes the focus when clicked), so the page around keeps its keys.
    this.keys = this.options.keys ?? this.canvas;
    if (this.keys === this.canvas && !this.canvas.hasAttribute("tabindex")) this.canvas.tabIndex = 0;
    this.onKey = (event) => {
      // The key map is controls.py's, from scene.json.
      const action = this.data.controls.keys[event.key.length === 1 ? event.key.toLowerCase() : event.key] ?? "";
      if (action.startsWith("metal ")) this.material = action.slice("metal ".length);
      else if (action === "pause") this.paused = !this.paused;
      else if (action === "reset camera") this.control.reset();
      else if (action === "hide status") this.options.onHideStatus?.();
      else if (action.startsWith("sun ") && this.shared.atmosphere) this.askSun(action);
      else return;
      event.preventDefault();
      this.showStatus();
      this.requestDraw();
    };
    this.keys.addEventListener("keydown", this.onKey);

    let dragFrom = null;
    this.canvas.addEventListener("pointerdown", (event) => {
      if (event.button !== 0) return;
      dragFrom = [event.clientX, event.clientY];
      if (this.keys === this.canvas) this.canvas.focus({ preventScroll: true });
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
    const time = this.time(frame);
    const camera = frame === null ? this.control.camera(time) : cameraAt(this.data.scene.camera, time);
    aspect ??= this.renderer.size[1] ? this.renderer.size[0] / this.renderer.size[1] : 4 / 3;
    return {
      frame: frame ?? this.frames,
      time,
      eye: camera.eye,
      target: camera.target,
      aspect,
      ...cameraMatrices(camera, aspect),
      materials: sphereMaterials(this.data, time, frame === null ? this.material : null),
      material: this.material,
      paused: this.paused,
      animated: this.animated(),
      drawn: this.drawn,
      canvas: [this.canvas.width, this.canvas.height],
      sunElevation: this.shared.atmosphere?.sun_elevation ?? null,
      skyMoves: this.skyMoves ?? 0, // the sky made again for a moved sun, however many asks
      skyUpdating: Boolean(this.sunMoving),
    };
  }

  // Frame `frame` of the scene (its own camera and metals) rendered offscreen.
  async snapshot({ frame = 0, width = 640, height = 480 } = {}) {
    const limit = this.device.limits.maxTextureDimension2D;
    const time = this.time(frame);
    checkNumber(width, "width", 1, limit);
    checkNumber(height, "height", 1, limit);
    this.offscreen ??= new SceneRenderer(this.shared, "rgba8unorm");
    const texture = this.device.createTexture({ label: "snapshot colour", size: [width, height], format: "rgba8unorm", usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC });
    await this.followSun(time);
    this.offscreen.resize(width, height);
    this.offscreen.update(cameraAt(this.data.scene.camera, time), sphereMaterials(this.data, time), time);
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
