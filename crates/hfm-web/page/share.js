// Files for the user to keep, and the link that encodes the view.
const $ = (id) => document.getElementById(id);

export function download(name, type, data) {
  const url = URL.createObjectURL(data instanceof Blob ? data : new Blob([data], { type }));
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

// The scenario and the target in the URL's fragment.
export function shareLink() {
  const p = new URLSearchParams();
  p.set('links', $('links').value);
  p.set('length', $('length').value);
  p.set('mass', $('mass').value);
  p.set('damping', $('damping').value);
  p.set('mass_at', $('mass-at').value);
  p.set('starts', $('starts').value);
  p.set('range', $('torque-range').value);
  const pegs = $('obstacles').value.trim();
  if (pegs) p.set('pegs', pegs.split('\n').join(';'));
  p.set('target', `${$('target-x').value},${$('target-y').value}`);
  const url = `${location.origin}${location.pathname}#${p}`;
  history.replaceState(null, '', url);
  if (navigator.clipboard) navigator.clipboard.writeText(url).catch(() => {});
  return url;
}

export function readLink() {
  const p = new URLSearchParams(location.hash.slice(1));
  const set = (key, id) => {
    if (p.has(key)) $(id).value = p.get(key);
  };
  set('links', 'links');
  set('length', 'length');
  set('mass', 'mass');
  set('damping', 'damping');
  set('mass_at', 'mass-at');
  set('starts', 'starts');
  set('range', 'torque-range');
  if (p.has('pegs')) $('obstacles').value = p.get('pegs').split(';').join('\n');
  if (p.has('target')) {
    const [x, y] = p.get('target').split(',');
    $('target-x').value = x;
    $('target-y').value = y;
    return true;
  }
  return false;
}
