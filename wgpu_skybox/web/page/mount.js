// The sky in one's own page: mount(canvas, sceneUrl) draws the scene that 'wgpu-skybox
// web' wrote (its scene.json, the shaders/ and modules beside it) into any canvas, with
// the same drag, wheel and keys as the generated page. The generated page's own entry
// (skybox.js) is this call on its full-window canvas.
//
//   import { mount } from "./site/mount.js";
//   const sky = await mount(document.querySelector("#sky"), "./site/scene.json");
//   sky.state(); await sky.snapshot({ frame: 0, width: 320, height: 240 }); sky.destroy();
//
// The promise rejects with a PageError (its message says what to do) where the scene
// cannot be drawn; a failure later (a lost device) goes to `onError`.

import { PageError, fetchSiteFile } from "./errors.js";
import { countResources } from "./gpu.js";
import { Page, canvasPresents } from "./page.js";
import { Shared } from "./resources.js";

async function sceneData(base) {
  let data;
  try {
    data = JSON.parse(await (await fetchSiteFile("scene.json", base)).text());
  } catch (error) {
    throw error instanceof PageError ? error : new PageError(`scene.json is not valid JSON (${error.message}): write the site again with 'wgpu-skybox web'`);
  }
  if (data.format !== 1) throw new PageError(`scene.json has format ${data.format}, this page reads format 1: write the site again with 'wgpu-skybox web'`);
  data.base = base; // where its other files are fetched from
  return data;
}

async function requestDevice(data) {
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
  try {
    return [adapter, await adapter.requestDevice({ requiredFeatures: wanted })];
  } catch (error) {
    throw new PageError(`the WebGPU device could not be created (${error.message}): close other GPU-heavy tabs and reload`);
  }
}

// options: status (an element for the status line), sunHelp (one shown where "," and "."
// move a sun), keys (what listens for the keys: the canvas, made focusable, by default),
// onError (a failure after the mount; console.error by default), onHideStatus (the H key).
export async function mount(canvas, sceneUrl = "scene.json", options = {}) {
  if (!(canvas instanceof HTMLCanvasElement)) throw new TypeError(`mount needs a <canvas> element, not ${canvas}`);
  if (!navigator.gpu) {
    throw new PageError(
      "This browser has no WebGPU. Open the page in a browser that has it: a current Chrome or Edge, " +
        "Firefox 141 or later on Windows, or Safari 26; on Linux, Chrome may need " +
        "chrome://flags/#enable-unsafe-webgpu. The page must come from http://127.0.0.1, localhost or https.",
    );
  }
  const onError = options.onError ?? ((error) => console.error(`wgpu-skybox: ${error.message}`));
  const base = new URL(sceneUrl, document.baseURI).href;
  const data = await sceneData(base);
  const presents = await canvasPresents(onError);
  const [adapter, device] = await requestDevice(data);
  const live = countResources(device);
  device.lost.then((info) => {
    if (info.reason !== "destroyed") onError(new PageError(`the WebGPU device was lost (${info.message}): reload the page`));
  });
  device.addEventListener("uncapturederror", (event) => onError(new PageError(`WebGPU reported an error: ${event.error.message}`)));

  const steps = data.plan.cubemap?.build.steps.filter((s) => s.step === "compute") ?? [];
  const names = new Set([...data.plan.passes, ...steps].flatMap((p) => p.shader));
  const sources = {};
  await Promise.all([...names].map(async (name) => (sources[name] = await (await fetchSiteFile(`shaders/${name}.wgsl`, base)).text())));

  device.pushErrorScope("validation");
  const shared = await Shared.create(device, data, sources);
  const page = new Page(device, shared, presents, { ...options, canvas, onError });
  const error = await device.popErrorScope();
  if (error) throw new PageError(`WebGPU refused the scene's pipelines: ${error.message}`);
  page.requestDraw();
  const info = adapter.info ?? {};
  return {
    adapter: [info.vendor, info.architecture, info.description].filter(Boolean).join(" "),
    format: page.format,
    presentation: page.presenter.name,
    scene: data,
    state: (frame = null, aspect = null) => page.state(frame, aspect),
    snapshot: (snapshotOptions) => page.snapshot(snapshotOptions),
    faces: () => page.faces(),
    resources: () => ({ ...live }),
    destroy: () => page.destroy(),
  };
}
