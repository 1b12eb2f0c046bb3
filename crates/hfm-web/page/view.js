// The plane in true scale: the ideal disk, the covered region, the pegs, the
// chain, the TCP trail and the target. One scene, painted on the canvas or
// written as SVG by the same code.

const COLORS = {
  covered: [120, 170, 230],
  disk: '#1f3b57',
  peg: '#888',
  chain: '#222',
  ghost: '#aaa',
  trail: '#b03060',
  desired: '#777',
  closed: '#1a8f3c',
  open: '#e07b00',
  band: 'rgba(160, 60, 200, 0.18)',
  mean: '#7a2aa0',
  target: '#d00',
  nearest: '#e69500',
};

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.scene = null;
    this.coverage = null;
    this.target = null;
    this.nearest = null;
    this.path = null;
    this.t = 0;
    this.loop = null; // {desired, closed, open}: paths {x, y}
    this.bands = null; // {mean_x, mean_y, spread}
  }

  setScene(scene) {
    this.scene = scene;
  }

  setCoverage(c) {
    // One pixel per cell, row 0 of the raster (y = -radius) at the bottom.
    const img = document.createElement('canvas');
    img.width = c.size;
    img.height = c.size;
    const ctx = img.getContext('2d');
    const data = ctx.createImageData(c.size, c.size);
    const [r, g, b] = COLORS.covered;
    for (let j = 0; j < c.size; j++) {
      for (let i = 0; i < c.size; i++) {
        if (c.cells.charCodeAt(j * c.size + i) !== 49) continue;
        const k = 4 * ((c.size - 1 - j) * c.size + i);
        data.data[k] = r;
        data.data[k + 1] = g;
        data.data[k + 2] = b;
        data.data[k + 3] = 160;
      }
    }
    ctx.putImageData(data, 0, 0);
    this.coverage = { image: img, radius: c.radius };
  }

  clearCoverage() {
    this.coverage = null;
  }

  // Metres per pixel and the pixel of the motor axis.
  frame() {
    const w = this.canvas.width;
    const reach = this.scene ? this.scene.reach : 0.18;
    return { scale: (0.5 * w - 16) / reach, cx: 0.5 * w, cy: 0.5 * this.canvas.height };
  }

  toPixel([x, y]) {
    const f = this.frame();
    return [f.cx + f.scale * x, f.cy - f.scale * y];
  }

  // The point of the plane under a mouse event, m.
  toWorld(event) {
    // The drawing's box: inside the border, scaled as the page lays it out.
    const c = this.canvas;
    const rect = c.getBoundingClientRect();
    const px = ((event.clientX - rect.left - c.clientLeft) * c.width) / c.clientWidth;
    const py = ((event.clientY - rect.top - c.clientTop) * c.height) / c.clientHeight;
    const f = this.frame();
    return [(px - f.cx) / f.scale, (f.cy - py) / f.scale];
  }

  // Index of the peg under the point p (m), within 4 px of its rim; -1: none.
  pegAt([x, y]) {
    if (!this.scene) return -1;
    const slack = 4 / this.frame().scale;
    return this.scene.obstacles.findIndex((g) => Math.hypot(x - g.x, y - g.y) <= g.radius + slack);
  }

  // The path's duration, s (0 without a path).
  duration() {
    return this.path ? this.path.t[this.path.t.length - 1] : 0;
  }

  // The joints at time t, interpolated between frames.
  jointsAt(t) {
    const p = this.path;
    const n = p.t.length;
    let k = Math.min(Math.max(Math.floor(t * p.rate), 0), n - 1);
    while (k > 0 && p.t[k] > t) k--;
    while (k + 1 < n && p.t[k + 1] <= t) k++;
    if (k + 1 >= n) return p.joints[n - 1];
    const w = (t - p.t[k]) / (p.t[k + 1] - p.t[k]);
    return p.joints[k].map((v, i) => v + w * (p.joints[k + 1][i] - v));
  }

  // The trail: the path's points up to time t.
  trailTo(t) {
    const p = this.path;
    let lo = 0;
    let hi = p.path_t.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (p.path_t[mid] <= t) lo = mid + 1;
      else hi = mid;
    }
    const pts = [];
    for (let i = 0; i < lo; i++) pts.push([p.path_x[i], p.path_y[i]]);
    return pts;
  }

  paint(p) {
    const f = this.frame();
    p.clear(this.canvas.width, this.canvas.height);
    if (!this.scene) return;
    const R = this.scene.reach;
    if (this.coverage) {
      const r = this.coverage.radius;
      const [x0, y0] = this.toPixel([-r, r]);
      p.image(this.coverage.image, x0, y0, 2 * r * f.scale, 2 * r * f.scale);
    }
    p.circle(f.cx, f.cy, R * f.scale, { stroke: COLORS.disk, width: 1.5 });
    p.circle(f.cx, f.cy, 3, { fill: COLORS.disk });
    for (const peg of this.scene.obstacles) {
      const [x, y] = this.toPixel([peg.x, peg.y]);
      p.circle(x, y, peg.radius * f.scale, { fill: COLORS.peg });
    }
    if (this.bands) {
      const b = this.bands;
      for (let i = 0; i < b.spread.length; i++) {
        if (b.mean_x[i] === null || !Number.isFinite(b.spread[i])) continue;
        const [x, y] = this.toPixel([b.mean_x[i], b.mean_y[i]]);
        p.circle(x, y, Math.max(1, b.spread[i] * f.scale), { fill: COLORS.band });
      }
      const mean = [];
      for (let i = 0; i < b.spread.length; i++) {
        if (b.mean_x[i] !== null) mean.push(this.toPixel([b.mean_x[i], b.mean_y[i]]));
      }
      if (mean.length > 1) p.polyline(mean, { stroke: COLORS.mean, width: 1 });
    }
    if (this.loop) {
      for (const [key, dash] of [['desired', true], ['open', false], ['closed', false]]) {
        const q = this.loop[key];
        const pts = q.x.map((x, i) => this.toPixel([x, q.y[i]]));
        if (pts.length > 1) p.polyline(pts, { stroke: COLORS[key], width: 1.5, dash });
      }
    }
    const lw = Math.max(2, 2 * this.scene.link_radius * f.scale);
    if (this.path) {
      const trail = this.trailTo(this.t).map((q) => this.toPixel(q));
      if (trail.length > 1) p.polyline(trail, { stroke: COLORS.trail, width: 1.5 });
      this.chain(p, this.jointsAt(this.t), COLORS.chain, lw);
    } else {
      for (const joints of this.scene.starts) this.chain(p, joints.flat(), COLORS.ghost, lw);
    }
    if (this.nearest) {
      const [x, y] = this.toPixel(this.nearest);
      p.circle(x, y, 5, { stroke: COLORS.nearest, width: 2 });
    }
    if (this.target) {
      const [x, y] = this.toPixel(this.target);
      p.polyline([[x - 7, y - 7], [x + 7, y + 7]], { stroke: COLORS.target, width: 2 });
      p.polyline([[x - 7, y + 7], [x + 7, y - 7]], { stroke: COLORS.target, width: 2 });
    }
  }

  chain(p, flat, color, width) {
    const pts = [];
    for (let i = 0; i < flat.length; i += 2) pts.push(this.toPixel([flat[i], flat[i + 1]]));
    p.polyline(pts, { stroke: color, width });
    for (const [x, y] of pts.slice(1)) p.circle(x, y, Math.max(2.5, width), { fill: color });
  }

  draw() {
    this.paint(new CanvasPainter(this.canvas.getContext('2d')));
  }

  svg() {
    const s = new SvgPainter();
    this.paint(s);
    return s.text(this.canvas.width, this.canvas.height);
  }
}

class CanvasPainter {
  constructor(ctx) {
    this.ctx = ctx;
  }
  clear(w, h) {
    this.ctx.fillStyle = '#fff';
    this.ctx.fillRect(0, 0, w, h);
  }
  image(img, x, y, w, h) {
    this.ctx.imageSmoothingEnabled = false;
    this.ctx.drawImage(img, x, y, w, h);
  }
  circle(x, y, r, { fill, stroke, width }) {
    const c = this.ctx;
    c.beginPath();
    c.arc(x, y, r, 0, 2 * Math.PI);
    if (fill) {
      c.fillStyle = fill;
      c.fill();
    }
    if (stroke) {
      c.strokeStyle = stroke;
      c.lineWidth = width;
      c.stroke();
    }
  }
  polyline(pts, { stroke, width, dash }) {
    const c = this.ctx;
    c.setLineDash(dash ? [6, 4] : []);
    c.beginPath();
    c.moveTo(pts[0][0], pts[0][1]);
    for (const [x, y] of pts.slice(1)) c.lineTo(x, y);
    c.strokeStyle = stroke;
    c.lineWidth = width;
    c.lineJoin = 'round';
    c.stroke();
    c.setLineDash([]);
  }
}

class SvgPainter {
  constructor() {
    this.parts = [];
  }
  clear(w, h) {
    this.parts.push(`<rect width="${w}" height="${h}" fill="#fff"/>`);
  }
  image(img, x, y, w, h) {
    this.parts.push(
      `<image href="${img.toDataURL('image/png')}" x="${x}" y="${y}" width="${w}" height="${h}" ` +
        'style="image-rendering:pixelated"/>',
    );
  }
  circle(x, y, r, { fill, stroke, width }) {
    this.parts.push(
      `<circle cx="${x.toFixed(2)}" cy="${y.toFixed(2)}" r="${r.toFixed(2)}" fill="${fill || 'none'}"` +
        (stroke ? ` stroke="${stroke}" stroke-width="${width}"` : '') + '/>',
    );
  }
  polyline(pts, { stroke, width, dash }) {
    const d = pts.map(([x, y]) => `${x.toFixed(2)},${y.toFixed(2)}`).join(' ');
    this.parts.push(
      `<polyline points="${d}" fill="none" stroke="${stroke}" stroke-width="${width}" stroke-linejoin="round"` +
        (dash ? ' stroke-dasharray="6 4"' : '') + '/>',
    );
  }
  text(w, h) {
    return `<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${h}" viewBox="0 0 ${w} ${h}">\n${this.parts.join('\n')}\n</svg>\n`;
  }
}
