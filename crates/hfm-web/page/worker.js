// The engine's loader: hfm_web.wasm, compiled from hfm-core, answers one JSON
// request at a time through its plain C ABI (crates/hfm-web/src/ffi.rs).
// Runs in a Web Worker so that the page stays live while it computes.
'use strict';

// The page compiles the module once (engine.js) and hands it to each worker.
let exports = null;
let loaded;
const ready = new Promise((resolve) => {
  loaded = resolve;
});

const encoder = new TextEncoder();
const decoder = new TextDecoder();

function answer(text) {
  const bytes = encoder.encode(text);
  const at = exports.hfm_request(bytes.length);
  new Uint8Array(exports.memory.buffer, at, bytes.length).set(bytes);
  const code = exports.hfm_answer();
  // Views after the call: answering may have grown the memory.
  const out = new Uint8Array(exports.memory.buffer, exports.hfm_answer_ptr(), exports.hfm_answer_len());
  return { code, text: decoder.decode(out) };
}

self.onmessage = async (event) => {
  if (event.data.module) {
    const instance = await WebAssembly.instantiate(event.data.module, {});
    exports = instance.exports;
    loaded();
    return;
  }
  const { id, request } = event.data;
  try {
    await ready;
    const t0 = performance.now();
    const { code, text } = answer(JSON.stringify(request));
    const ms = performance.now() - t0;
    self.postMessage({ id, ok: code === 0, text, ms });
  } catch (e) {
    // A trap leaves the module unusable: say so; the page reloads the worker.
    self.postMessage({ id, ok: false, text: `the engine failed: ${e.message}`, ms: 0, fatal: true });
  }
};
