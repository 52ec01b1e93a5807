// What the page says when it cannot go on: a PageError's message is shown as it is (any
// other error as "unexpected error: ..."); a file of the site fetched, the API's arguments checked.

export class PageError extends Error {}

// A file of the site (by its name in the site, from the folder of `base`: scene.json's
// URL), or the error that says to serve the whole folder.
export async function fetchSiteFile(name, base = document.baseURI) {
  const response = await fetch(new URL(name, base), { cache: "no-store" });
  if (!response.ok) throw new PageError(`${name} could not be loaded (HTTP ${response.status}): serve the whole folder that 'wgpu-skybox web' wrote`);
  return response;
}

export function checkNumber(value, name, low, high) {
  if (!Number.isInteger(value) || value < low || value > high) throw new RangeError(`${name} must be a whole number in ${low} .. ${high}, not ${value}`);
  return value;
}
