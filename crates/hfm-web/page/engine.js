// The engine in a Web Worker (worker.js): one request at a time, in order.
export class Engine {
  constructor() {
    this.pending = new Map();
    this.next = 1;
    this.start();
  }

  start() {
    this.worker = new Worker('worker.js');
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
    const id = this.next++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ id, request });
    });
  }
}
