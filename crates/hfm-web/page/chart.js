// The torque per tick of the closed and the open loop, drawn on the panel's canvas.

// The torque of the closed loop (commanded and applied) and of the open loop over time.
export function drawTorqueChart(c) {
  const canvas = document.getElementById('torque-chart');
  canvas.classList.add('shown');
  const ctx = canvas.getContext('2d');
  const [w, h] = [canvas.width, canvas.height];
  const m = { l: 52, r: 8, t: 8, b: 22 };
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, w, h);
  const series = [
    [c.open.t, c.open.applied, '#e07b00'],
    [c.closed.t, c.closed.applied, 'rgba(26, 143, 60, 0.35)'],
    [c.closed.t, c.closed.command, '#1a8f3c'],
  ];
  const all = series.flatMap(([, v]) => v);
  let [lo, hi] = [Math.min(...all), Math.max(...all)];
  if (hi - lo < 1e-12) [lo, hi] = [lo - 1e-3, hi + 1e-3];
  const tEnd = Math.max(...series.map(([t]) => t[t.length - 1] || 0));
  const X = (t) => m.l + ((w - m.l - m.r) * t) / tEnd;
  const Y = (v) => h - m.b - ((h - m.t - m.b) * (v - lo)) / (hi - lo);
  ctx.strokeStyle = '#999';
  ctx.strokeRect(m.l, m.t, w - m.l - m.r, h - m.t - m.b);
  ctx.fillStyle = '#444';
  ctx.font = '11px sans-serif';
  ctx.fillText(`${hi.toPrecision(3)}`, 2, m.t + 9);
  ctx.fillText(`${lo.toPrecision(3)}`, 2, h - m.b);
  ctx.fillText('N m', 2, h / 2);
  ctx.fillText('0', m.l, h - 6);
  ctx.fillText(`${tEnd.toFixed(2)} s`, w - m.r - 40, h - 6);
  for (const [t, v, color] of series) {
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    t.forEach((ti, i) => (i ? ctx.lineTo(X(ti), Y(v[i])) : ctx.moveTo(X(ti), Y(v[i]))));
    ctx.stroke();
  }
}
