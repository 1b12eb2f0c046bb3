// The panels: their text read as the engine's setup (a scenario file and the
// start set) and filled from the engine's defaults.
const $ = (id) => document.getElementById(id);

// A comma-separated list of numbers; `name` labels it in errors.
export function numbers(text, name) {
  const parts = String(text).split(',').map((s) => s.trim()).filter((s) => s !== '');
  const v = parts.map(Number);
  const bad = parts.find((s, i) => !Number.isFinite(v[i]));
  if (bad !== undefined) throw new Error(`${name}: "${bad}" is not a number`);
  if (v.length === 0) throw new Error(`${name}: a value is needed`);
  return v;
}

// One value when all are equal, as the scenario file allows.
export function listText(v) {
  const a = Array.isArray(v) ? v : [v];
  return a.every((x) => x === a[0]) ? String(a[0]) : a.join(',');
}

export function pegsOf(text) {
  return String(text)
    .split(/[\n;]/)
    .map((s) => s.trim())
    .filter((s) => s !== '')
    .map((line) => {
      const v = numbers(line, 'pegs');
      if (v.length !== 3) throw new Error(`pegs: "${line}" needs x,y,r`);
      return { x: v[0], y: v[1], radius: v[2] };
    });
}

// The panels as the engine's setup: a scenario file and the start set.
export function readPanels() {
  const links = Number($('links').value);
  if (!Number.isInteger(links) || links < 1) throw new Error(`links: "${$('links').value}" is not a whole number >= 1`);
  const range = numbers($('torque-range').value, 'torque limit');
  if (range.length !== 2) throw new Error('torque limit: needs two values lo,hi (N m)');
  const chain = {
    links,
    length: numbers($('length').value, 'lengths'),
    mass: numbers($('mass').value, 'masses'),
    damping: numbers($('damping').value, 'damping'),
    mass_at: numbers($('mass-at').value, 'mass position')[0],
  };
  const scenario = { chain };
  const pegs = pegsOf($('obstacles').value);
  if (pegs.length) scenario.obstacle = pegs;
  return { scenario, starts_deg: numbers($('starts').value, 'start angles'), torque_range: range };
}

export function fillPanels(file, starts, range) {
  const c = file.chain;
  $('links').value = c.links;
  $('length').value = listText(c.length);
  $('mass').value = listText(c.mass);
  $('damping').value = listText(c.damping);
  $('mass-at').value = c.mass_at;
  $('starts').value = starts.join(',');
  $('torque-range').value = range.join(',');
  const limit = Math.max(Math.abs(range[0]), Math.abs(range[1]));
  $('limit').value = String(limit);
  $('limit-shown').textContent = String(limit);
  $('obstacles').value = (file.obstacle || []).map((p) => `${p.x},${p.y},${p.radius}`).join('\n');
}

// The target of the inputs, m; an error names what is not a number.
export function readTarget() {
  const [tx, ty] = [$('target-x').value.trim(), $('target-y').value.trim()];
  const target = [Number(tx), Number(ty)];
  if (tx === '' || ty === '' || !target.every(Number.isFinite)) {
    throw new Error(`target: "${tx}, ${ty}" is not a point (m)`);
  }
  return target;
}
