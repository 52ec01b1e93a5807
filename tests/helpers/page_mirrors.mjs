// The page's mirrored functions run in node for tests/web/test_page_mirrors.py.
//   node page_mirrors.mjs PAGE_FOLDER describe   the contract and every mirrored module's exports
//   node page_mirrors.mjs PAGE_FOLDER < cases    each case's result, as JSON
// A case: {name, args, bytes: [indices of args given as Uint8Array], calls: [[method, ...args]]}
// (calls: name is a class, made with args, and each call's result is returned).
import { readFileSync } from "node:fs";
import { pathToFileURL } from "node:url";

const [folder, mode] = process.argv.slice(2);
const { MIRRORS, MIRRORED_MODULES } = await import(pathToFileURL(`${folder}/mirrors.js`).href);
const functions = Object.assign({}, ...Object.values(MIRRORED_MODULES));
const plain = (value) => JSON.stringify(value, (key, v) => (ArrayBuffer.isView(v) ? Array.from(v) : v === undefined ? null : v));

function run({ name, args, bytes = [], calls = null }) {
  args = args.map((a, i) => (bytes.includes(i) ? Uint8Array.from(a) : a));
  try {
    if (calls === null) return { value: functions[name](...args) };
    const object = new functions[name](...args);
    return { value: calls.map(([method, ...rest]) => object[method](...rest) ?? null) };
  } catch (error) {
    return { error: error.message };
  }
}

if (mode === "describe") {
  const exports = Object.fromEntries(Object.entries(MIRRORED_MODULES).map(([file, m]) => [file, Object.keys(m)]));
  const kinds = Object.fromEntries(Object.keys(MIRRORS).map((name) => [name, typeof functions[name]]));
  process.stdout.write(plain({ mirrors: MIRRORS, exports, kinds }));
} else {
  process.stdout.write(plain(JSON.parse(readFileSync(0, "utf8")).map(run)));
}
