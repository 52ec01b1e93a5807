// The page's JavaScript (wgpu_skybox/site), linted by `make lint` and the tests: the
// core of ESLint's recommended rules, for a browser module that uses WebGPU. No
// imports, so the config works wherever ESLint itself was installed (tests/.node).
const browser = [
  "window", "document", "navigator", "fetch", "performance", "atob", "btoa", "console",
  "requestAnimationFrame", "setTimeout", "clearTimeout", "ResizeObserver", "matchMedia",
  "getComputedStyle", "Image", "ImageData", "OffscreenCanvas", "createImageBitmap", "URL",
  "HTMLCanvasElement",
  "GPUBufferUsage", "GPUTextureUsage", "GPUShaderStage", "GPUMapMode",
];

export default [
  {
    files: ["wgpu_skybox/web/page/**/*.js"],
    languageOptions: {
      ecmaVersion: 2024,
      sourceType: "module",
      globals: Object.fromEntries(browser.map((name) => [name, "readonly"])),
    },
    rules: {
      "no-undef": "error",
      "no-unused-vars": ["error", { args: "none" }],
      "no-redeclare": "error",
      "no-dupe-keys": "error",
      "no-dupe-class-members": "error",
      "no-duplicate-case": "error",
      "no-unreachable": "error",
      "no-const-assign": "error",
      "no-self-assign": "error",
      "no-self-compare": "error",
      "no-fallthrough": "error",
      "no-empty": "error",
      "no-unsafe-finally": "error",
      "no-unsafe-negation": "error",
      "use-isnan": "error",
      "valid-typeof": "error",
      "no-constant-condition": "error",
      "no-cond-assign": "error",
      "no-async-promise-executor": "error",
      "require-yield": "error",
      eqeqeq: "error",
      "prefer-const": "error",
      "no-var": "error",
    },
  },
];
