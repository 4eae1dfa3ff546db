// report.html's script: decodes the embedded positions, draws the plane once (axes in
// metres, obstacles, paths, starts, targets, goal) and the robots' bodies, sensing discs and
// communication edges at the slider's tick, and redraws those whenever the slider moves.
// Nothing is fetched.
(() => {
  'use strict';
  const data = JSON.parse(document.getElementById('swarm-data').textContent);
  const NS = 'http://www.w3.org/2000/svg';
  const svg = document.getElementById('plane');
  const slider = document.getElementById('time');
  const readout = document.getElementById('tick-readout');
  const cursor = document.getElementById('timeline-cursor');
  const n = data.ids.length;
  const frames = data.frames;
  const F = frames.length;
  if (F === 0 || n === 0) {
    readout.textContent = 'no tick was recorded';
    slider.disabled = true;
    return;
  }

  // Positions: frame-major little-endian f64 pairs, exact at the frame ticks.
  const bin = atob(data.positions);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const view = new DataView(bytes.buffer);
  const pos = new Float64Array(bytes.length / 8);
  for (let i = 0; i < pos.length; i++) pos[i] = view.getFloat64(8 * i, true);
  const px = (f, i) => pos[2 * (f * n + i)];
  const py = (f, i) => pos[2 * (f * n + i) + 1];
  const colour = (i) => data.palette[i % data.palette.length];

  // The plane's extent, equal scale, 8 % margin; SVG y points down, so y is drawn as -y.
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const grow = (x, y, r = 0) => {
    x0 = Math.min(x0, x - r); x1 = Math.max(x1, x + r);
    y0 = Math.min(y0, y - r); y1 = Math.max(y1, y + r);
  };
  for (let k = 0; k < pos.length; k += 2) grow(pos[k], pos[k + 1], data.radius);
  for (const [x, y, , band] of data.obstacles) grow(x, y, band);
  for (const [x, y] of data.targets) grow(x, y);
  if (data.goal) grow(data.goal[0], data.goal[1]);
  let w = Math.max(x1 - x0, y1 - y0, 1e-9);
  const pad = 0.08 * w;
  w += 2 * pad;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  svg.setAttribute('viewBox', `${cx - w / 2} ${-cy - w / 2} ${w} ${w}`);
  svg.setAttribute('preserveAspectRatio', 'xMidYMid meet');
  const unit = w / 700; // about one screen pixel at the page's width

  const el = (name, attrs, parent) => {
    const e = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    parent.appendChild(e);
    return e;
  };
  const layer = (cls) => el('g', { class: cls }, svg);

  // Axes: a grid at a round step with its values, in metres, along the bottom and left.
  const axes = layer('axes');
  const raw = w / 6, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const digits = Math.max(0, -Math.floor(Math.log10(step)));
  const left = cx - w / 2, right = cx + w / 2, bottom = cy - w / 2, top = cy + w / 2;
  const label = (text, attrs) => {
    const t = el('text', { class: 'axis-label', 'font-size': 11 * unit, ...attrs }, axes);
    t.textContent = text;
    return t;
  };
  for (let x = Math.ceil(left / step) * step; x <= right; x += step) {
    el('line', { class: 'grid', x1: x, y1: -top, x2: x, y2: -bottom }, axes);
    label(x.toFixed(digits), { x, y: -bottom - 4 * unit, 'text-anchor': 'middle', 'data-axis': 'x' });
  }
  for (let y = Math.ceil(bottom / step) * step; y <= top; y += step) {
    el('line', { class: 'grid', x1: left, y1: -y, x2: right, y2: -y }, axes);
    label(y.toFixed(digits), { x: left + 4 * unit, y: -y - 3 * unit, 'data-axis': 'y' });
  }
  label('x (m)', { x: right - 4 * unit, y: -bottom - 18 * unit, 'text-anchor': 'end', class: 'axis-label axis-title' });
  label('y (m)', { x: left + 4 * unit, y: -top + 14 * unit, class: 'axis-label axis-title' });

  const obstacles = layer('obstacles');
  for (const [x, y, r, band] of data.obstacles) {
    el('circle', { class: 'band', cx: x, cy: -y, r: band }, obstacles);
    el('circle', { class: 'obstacle', cx: x, cy: -y, r }, obstacles);
  }
  const paths = layer('paths');
  for (let i = 0; i < n; i++) {
    const pts = [];
    for (let f = 0; f < F; f++) pts.push(`${px(f, i)},${-py(f, i)}`);
    el('polyline', { class: 'trail', points: pts.join(' '), stroke: colour(i) }, paths);
  }
  const marks = layer('marks');
  const s = 6 * unit;
  data.targets.forEach(([x, y], i) => {
    el('path', {
      class: 'target', stroke: colour(i),
      d: `M${x - s},${-y}h${2 * s}M${x},${-y - s}v${2 * s}`,
    }, marks);
  });
  if (data.goal) {
    const [gx, gy] = data.goal;
    const star = [];
    for (let k = 0; k < 10; k++) {
      const r = (k % 2 ? 5 : 12) * unit, a = Math.PI / 2 + (k * Math.PI) / 5;
      star.push(`${gx + r * Math.cos(a)},${-gy - r * Math.sin(a)}`);
    }
    el('polygon', { class: 'goal', points: star.join(' ') }, marks);
  }
  for (let i = 0; i < n; i++) {
    el('circle', { class: 'start', cx: px(0, i), cy: -py(0, i), r: 4 * unit, stroke: colour(i) }, marks);
  }

  // Sensing discs and communication edges at the shown tick, each with its toggle.
  const sensing = el('g', { id: 'sensing', class: 'sensing' }, svg);
  const discs = data.ids.map((id, i) =>
    el('circle', { 'data-robot': id, r: data.sensing, stroke: colour(i) }, sensing));
  const edgeLayer = el('g', { id: 'edges', class: 'edges' }, svg);
  const edges = data.edges.map(([i, j]) =>
    el('line', { 'data-edge': `${data.ids[i]}-${data.ids[j]}` }, edgeLayer));
  const toggle = (id, group, any) => {
    const box = document.getElementById(id);
    if (!any) { box.parentElement.hidden = true; group.style.display = 'none'; return; }
    const set = () => { group.style.display = box.checked ? '' : 'none'; };
    box.addEventListener('change', set);
    set();
  };
  toggle('show-edges', edgeLayer, edges.length > 0);
  toggle('show-sensing', sensing, data.sensing > 0);

  // The bodies: one circle per robot, cx = x and cy = -y at the shown tick.
  const robots = el('g', { id: 'robots', class: 'robots' }, svg);
  const body = Math.max(data.radius, 3 * unit);
  const circles = data.ids.map((id, i) =>
    el('circle', { 'data-robot': id, r: body, fill: colour(i), stroke: colour(i) }, robots));
  const labels = n <= 64 ? data.ids.map((id, i) => {
    const t = el('text', { class: 'label', 'data-label': id, fill: colour(i), 'font-size': 13 * unit }, robots);
    t.textContent = String(id);
    return t;
  }) : [];

  // The last frame at or before tick t.
  const frameAt = (t) => {
    let lo = 0, hi = F - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  };
  const last = data.ticks - 1;

  const show = (tick) => {
    const t = Math.max(0, Math.min(last, Math.round(tick)));
    const j = frameAt(t);
    const exact = frames[j] === t;
    const a = exact ? 0 : (t - frames[j]) / (frames[j + 1] - frames[j]);
    const at = [];
    for (let i = 0; i < n; i++) {
      let x = px(j, i), y = py(j, i);
      if (!exact) {
        x += a * (px(j + 1, i) - x);
        y += a * (py(j + 1, i) - y);
      }
      at.push([x, y]);
      circles[i].setAttribute('cx', x);
      circles[i].setAttribute('cy', -y);
      discs[i].setAttribute('cx', x);
      discs[i].setAttribute('cy', -y);
      if (labels.length) {
        labels[i].setAttribute('x', x + body + 2 * unit);
        labels[i].setAttribute('y', -y - body - 2 * unit);
      }
    }
    data.edges.forEach(([p, q], k) => {
      edges[k].setAttribute('x1', at[p][0]);
      edges[k].setAttribute('y1', -at[p][1]);
      edges[k].setAttribute('x2', at[q][0]);
      edges[k].setAttribute('y2', -at[q][1]);
    });
    robots.setAttribute('data-tick', t);
    robots.setAttribute('data-exact', exact);
    let text = `tick ${t} (of 0 to ${last}) · t = ${(t * data.dt).toFixed(3)} s`;
    if (!exact) text += ` · between recorded frames ${frames[j]} and ${frames[j + 1]} (interpolated)`;
    readout.textContent = text;
    if (cursor) {
      const cxl = 10 + 980 * (last > 0 ? t / last : 0);
      cursor.setAttribute('x1', cxl);
      cursor.setAttribute('x2', cxl);
    }
  };

  slider.addEventListener('input', () => show(Number(slider.value)));
  const jump = (t) => { slider.value = t; show(Number(slider.value)); };
  for (const e of document.querySelectorAll('[data-tick]')) {
    if (e.closest('#robots')) continue;
    e.addEventListener('click', () => jump(Number(e.getAttribute('data-tick'))));
  }

  // Play: the whole run in about ten seconds.
  const play = document.getElementById('play');
  let playing = false;
  const stepBy = Math.max(1, Math.round(data.ticks / 600));
  const frame = () => {
    if (!playing) return;
    const t = Number(slider.value) + stepBy;
    jump(Math.min(t, last));
    if (t >= last) { playing = false; play.textContent = '▶'; return; }
    requestAnimationFrame(frame);
  };
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? '❚❚' : '▶';
    if (playing) {
      if (Number(slider.value) >= last) jump(0);
      requestAnimationFrame(frame);
    }
  });

  // A link may name the tick to show: report.html#tick=1200.
  const named = /tick=(\d+)/.exec(window.location.hash);
  if (named) slider.value = named[1];
  show(Number(slider.value));
})();
