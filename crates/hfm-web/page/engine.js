// The engine in a Web Worker (worker.js): one request at a time, in order.

// hfm_web.wasm, fetched and compiled once for every engine of the page.
const compiled = fetch('hfm_web.wasm').then((r) => {
  if (!r.ok) throw new Error(`hfm_web.wasm: HTTP ${r.status}`);
  return r.arrayBuffer();
}).then((bytes) => WebAssembly.compile(bytes));

export class Engine {
  constructor() {
    this.pending = new Map();
    this.next = 1;
    this.start();
  }

  start() {
    this.worker = new Worker('worker.js');
    const worker = this.worker;
    compiled.then(
      (module) => worker.postMessage({ module }),
      (e) => {
        for (const p of this.pending.values()) p.reject(e);
        this.pending.clear();
        this.failed = e;
      },
    );
    this.worker.onmessage = (event) => {
      const { id, ok, text, ms, fatal } = event.data;
      const p = this.pending.get(id);
      this.pending.delete(id);
      if (fatal) {
        // The module trapped: start a fresh one for the next requests.
        this.worker.terminate();
        this.start();
      }
      if (!p) return;
      if (ok) p.resolve({ value: JSON.parse(text), ms });
      else p.reject(Object.assign(new Error(text), { ms }));
    };
  }

  // Send one request ({op: ..., ...}); resolves to {value, ms}.
  call(request) {
    if (this.failed) return Promise.reject(this.failed);
    const id = this.next++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ id, request });
    });
  }
}
