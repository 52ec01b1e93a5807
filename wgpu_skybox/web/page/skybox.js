// wgpu-skybox in the browser: the scene of scene.json drawn with the same WGSL as the
// desktop. Everything the page builds comes from scene.json (written by the Python
// code): the passes of the render plan, their pipeline states, the uniform layouts,
// the meshes and the metals. What the page must still compute itself (maths.js,
// scene.js, packing.js) follows the Python code, each function named with its Python
// counterpart in mirrors.js. This entry module is the generated page: mount.js on its
// full-window canvas, its status line, its failures shown on the page, and its API
// (window.skybox).

import { PageError } from "./errors.js";
import { mount } from "./mount.js";

const api = (window.skybox = {});
let readyResolve, readyReject;
api.ready = new Promise((resolve, reject) => {
  readyResolve = resolve;
  readyReject = reject;
});
api.ready.catch(() => {}); // a failure is shown on the page, not as an unhandled rejection

let failed = false;
function fail(error) {
  if (failed) return;
  failed = true;
  const text = error instanceof PageError ? error.message : `unexpected error: ${error?.message ?? error}`;
  document.getElementById("message-text").textContent = text;
  document.body.classList.add("failed");
  readyReject(new Error(text));
}

mount(document.getElementById("view"), "scene.json", {
  status: document.getElementById("status"),
  sunHelp: document.getElementById("sun-help"),
  keys: window,
  onError: fail,
  onHideStatus: () => document.body.classList.toggle("quiet"),
})
  .then((sky) => {
    Object.assign(api, sky);
    readyResolve({ adapter: sky.adapter, format: sky.format, presentation: sky.presentation });
  })
  .catch(fail);
