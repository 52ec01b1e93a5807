// wgpu-skybox in the browser: the scene of scene.json drawn with the same WGSL as the
// desktop. Everything the page builds comes from scene.json (written by the Python
// code): the passes of the render plan, their pipeline states, the uniform layouts,
// the meshes and the metals. What the page must still compute itself (maths.js,
// scene.js, packing.js) follows the Python code, each function named with its Python
// counterpart in mirrors.js. This entry module fetches the scene, asks for the device
// and starts the page (page.js).

import { PageError, fetchSiteFile } from "./errors.js";
import { countResources } from "./gpu.js";
import { Page, api, canvasPresents, fail, resolveReady } from "./page.js";
import { Shared } from "./resources.js";

const fetchText = async (name) => (await fetchSiteFile(name)).text();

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

  const steps = data.plan.cubemap?.build.steps.filter((s) => s.step === "compute") ?? [];
  const names = new Set([...data.plan.passes, ...steps].flatMap((p) => p.shader));
  const sources = {};
  await Promise.all([...names].map(async (name) => (sources[name] = await fetchText(`shaders/${name}.wgsl`))));

  device.pushErrorScope("validation");
  const shared = await Shared.create(device, data, sources);
  const page = new Page(device, shared, presents);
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
  resolveReady({ adapter: adapterName, format: page.format, presentation: page.presenter.name });
}

start().catch(fail);
