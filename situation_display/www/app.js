// The situation page: reads /events (server-sent events; /state.json once at
// start) and draws the snapshot (docs/display.md has its schema).  Plain
// JavaScript, no libraries, nothing from the network but this server.
'use strict';

// Okabe-Ito: colour-blind-safe.  The verdict is also a shape and a label.
const VERDICT = {
  AT_RISK: { colour: '#D55E00', label: 'AT RISK', shape: 'triangle' },
  SAFE_BY_DISTANCE: { colour: '#009E73', label: 'SAFE (distance)', shape: 'circle' },
  SAFE_BY_TIME: { colour: '#0072B2', label: 'SAFE (time)', shape: 'square' },
  NO_DATA: { colour: '#6b6b6b', label: 'NO DATA', shape: 'cross' },
};
const BODY_COLOURS = ['#E69F00', '#56B4E9', '#CC79A7', '#F0E442', '#000000'];
const STALE_LINK_S = 5; // no event for this long: the link to the display is lost

let snap = null;        // the latest snapshot
let recvMs = 0;         // performance.now() when it came
let lastEventMs = 0;    // any event, heartbeats included
let userAlt = null;     // the slider, once the user moved it

const $ = (id) => document.getElementById(id);

function fmtS(s) {
  if (s === null || s === undefined || !isFinite(s)) return '–';
  const a = Math.abs(s), sign = s < 0 ? '−' : '';
  if (a < 60) return sign + a.toFixed(0) + ' s';
  const m = Math.floor(a / 60);
  return sign + m + ' min ' + Math.round(a - 60 * m) + ' s';
}
function fmtKm(m) { return m === null || m === undefined ? '–' : (m / 1000).toFixed(2) + ' km'; }
function fmtLL(lat, lon) {
  return Math.abs(lat).toFixed(4) + '°' + (lat >= 0 ? 'N' : 'S') + ' ' +
         Math.abs(lon).toFixed(4) + '°' + (lon >= 0 ? 'E' : 'W');
}
function td(text, cls) {
  const c = document.createElement('td');
  c.textContent = text;
  if (cls) c.className = cls;
  return c;
}

// Now on the display's clock (it may be simulated, running `scale` times as fast).
function nowUtc() {
  if (!snap) return NaN;
  return snap.clock.now_utc_s + (performance.now() - recvMs) / 1000 * snap.clock.scale;
}

function altitude() {
  return Number($('alt').value);
}

// The level of a body's pipeline at height h above the site (the slider
// moves on the level grid, so this is a level of the pipeline, or null).
function levelAt(body, h) {
  if (!body.levels) return null;
  let best = null;
  for (const l of body.levels)
    if (best === null || Math.abs(l.h_agl_m - h) < Math.abs(best.h_agl_m - h)) best = l;
  if (best && Math.abs(best.h_agl_m - h) > (snap.mission.level_step_m || 100) / 2) return null;
  return best;
}

function safeIn(body, l) {
  if (!l) return '–';
  if (l.state === 'passed') return 'safe: below it';
  if (l.state === 'not_reached') return 'never at this height';
  const left = body.t_origin_utc_s + l.safe_time_s - nowUtc();
  return left > 0 ? fmtS(left) : 'safe time passed ' + fmtS(-left) + ' ago';
}

// When the body is expected on the ground, from now.
function landingIn(body) {
  const left = body.t_origin_utc_s + body.expected_landing.time_s - nowUtc();
  return left > 0 ? 'in ' + fmtS(left) : 'expected ' + fmtS(-left) + ' ago';
}

// ---- map ----

function projection(canvas, pts) {
  const site = snap.mission.site;
  const kx = 111320 * Math.cos(site.lat * Math.PI / 180), ky = 110574;
  let x0 = -5000, x1 = 5000, y0 = -5000, y1 = 5000;
  for (const p of pts) {
    const x = (p.lon - site.lon) * kx, y = (p.lat - site.lat) * ky, r = p.r || 0;
    x0 = Math.min(x0, x - r); x1 = Math.max(x1, x + r);
    y0 = Math.min(y0, y - r); y1 = Math.max(y1, y + r);
  }
  // room on the right for the helicopters' labels
  const padL = 40, padR = 170, pad = 40;
  const w = canvas.width - padL - padR, h = canvas.height - 2 * pad;
  const s = Math.min(w / (x1 - x0), h / (y1 - y0)); // pixels per metre
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, X0 = padL + w / 2;
  return {
    s, kx, ky,
    px: (lat, lon) => [X0 + ((lon - site.lon) * kx - cx) * s,
                       canvas.height / 2 - ((lat - site.lat) * ky - cy) * s],
    ll: (X, Y) => [site.lat + (cy + (canvas.height / 2 - Y) / s) / ky,
                   site.lon + (cx + (X - X0) / s) / kx],
  };
}

function niceStep(x) {
  const p = Math.pow(10, Math.floor(Math.log10(x))), m = x / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

function marker(ctx, x, y, shape, colour, size) {
  ctx.save();
  ctx.fillStyle = colour;
  ctx.strokeStyle = '#000';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  if (shape === 'triangle') {
    ctx.moveTo(x, y - size); ctx.lineTo(x + size, y + size * 0.8); ctx.lineTo(x - size, y + size * 0.8);
    ctx.closePath();
  } else if (shape === 'square') {
    ctx.rect(x - size * 0.8, y - size * 0.8, size * 1.6, size * 1.6);
  } else if (shape === 'circle') {
    ctx.arc(x, y, size, 0, 2 * Math.PI);
  } else {
    ctx.lineWidth = 4;
    ctx.strokeStyle = colour;
    ctx.moveTo(x - size, y - size); ctx.lineTo(x + size, y + size);
    ctx.moveTo(x + size, y - size); ctx.lineTo(x - size, y + size);
    ctx.stroke();
    ctx.restore();
    return;
  }
  ctx.fill();
  ctx.stroke();
  ctx.restore();
}

function drawMap() {
  const canvas = $('map'), ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!snap) return;
  const h = altitude();
  const pts = [];
  snap.bodies.forEach((b) => {
    const l = levelAt(b, h);
    if (l && l.state === 'reached') pts.push({ lat: l.lat, lon: l.lon, r: l.radius_m });
    if (b.expected_landing) pts.push(b.expected_landing);
    if (b.track) pts.push(b.track);
  });
  snap.helicopters.forEach((c) => { if (c.position) pts.push(c.position); });
  const P = projection(canvas, pts);

  // latitude/longitude grid
  const [latTop, lonLeft] = P.ll(0, 0), [latBot, lonRight] = P.ll(canvas.width, canvas.height);
  const step = niceStep((lonRight - lonLeft) / 6);
  ctx.strokeStyle = '#ddd'; ctx.fillStyle = '#555'; ctx.lineWidth = 1; ctx.font = '11px sans-serif';
  for (let lon = Math.ceil(lonLeft / step) * step; lon < lonRight; lon += step) {
    const [x] = P.px(latTop, lon);
    ctx.beginPath(); ctx.moveTo(x, 0); ctx.lineTo(x, canvas.height); ctx.stroke();
    ctx.fillText(lon.toFixed(3) + '°', x + 2, canvas.height - 4);
  }
  for (let lat = Math.ceil(latBot / step) * step; lat < latTop; lat += step) {
    const [, y] = P.px(lat, lonLeft);
    ctx.beginPath(); ctx.moveTo(0, y); ctx.lineTo(canvas.width, y); ctx.stroke();
    ctx.fillText(lat.toFixed(3) + '°', 2, y - 2);
  }
  // scale bar
  const barM = niceStep(canvas.width / P.s / 5), barPx = barM * P.s;
  ctx.fillStyle = '#000'; ctx.fillRect(canvas.width - barPx - 20, 16, barPx, 5);
  ctx.fillText((barM >= 1000 ? barM / 1000 + ' km' : barM + ' m'), canvas.width - barPx - 20, 34);
  ctx.fillText('N ↑', canvas.width - 40, 50);

  // the site
  const site = snap.mission.site;
  const [sx, sy] = P.px(site.lat, site.lon);
  ctx.strokeStyle = '#000'; ctx.lineWidth = 2;
  ctx.beginPath(); ctx.moveTo(sx - 8, sy); ctx.lineTo(sx + 8, sy); ctx.moveTo(sx, sy - 8); ctx.lineTo(sx, sy + 8); ctx.stroke();
  ctx.fillStyle = '#000'; ctx.fillText('site ' + site.name, sx + 6, sy + 14);

  // pipelines at the altitude, landing points, tracks
  snap.bodies.forEach((b, i) => {
    const col = BODY_COLOURS[i % BODY_COLOURS.length];
    if (b.state !== 'ok') {
      if (b.track) marker(ctx, ...P.px(b.track.lat, b.track.lon), 'cross', VERDICT.NO_DATA.colour, 6);
      return; // never drawn as if valid
    }
    const l = levelAt(b, h);
    if (l && l.state === 'reached') {
      const [x, y] = P.px(l.lat, l.lon);
      ctx.beginPath(); ctx.arc(x, y, Math.max(2, l.radius_m * P.s), 0, 2 * Math.PI);
      ctx.fillStyle = col + '33'; ctx.fill();
      ctx.strokeStyle = col; ctx.lineWidth = 2.5; ctx.stroke();
      // the containment circle at the mission's decision probability: its
      // upper bound where formed (as the exports and the decision), else none
      const dp = snap.mission.decision ? snap.mission.decision.probability : null;
      for (const c of (l.containment || [])) {
        if (dp === null || Math.abs(c.probability - dp) > 1e-9 || c.radius_hi_m === null) continue;
        ctx.save(); ctx.setLineDash([6, 4]);
        ctx.beginPath(); ctx.arc(x, y, c.radius_hi_m * P.s, 0, 2 * Math.PI); ctx.stroke();
        ctx.restore();
      }
      ctx.fillStyle = '#000';
      ctx.fillText(b.name + ' ' + safeIn(b, l), x + 4, y - Math.max(4, l.radius_m * P.s) - 4);
    }
    if (b.expected_landing) {
      const [x, y] = P.px(b.expected_landing.lat, b.expected_landing.lon);
      ctx.strokeStyle = col; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(x - 6, y - 6); ctx.lineTo(x + 6, y + 6); ctx.moveTo(x + 6, y - 6); ctx.lineTo(x - 6, y + 6); ctx.stroke();
    }
    if (b.track) {
      const [x, y] = P.px(b.track.lat, b.track.lon);
      ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.fillStyle = col; ctx.fill();
      ctx.strokeStyle = '#000'; ctx.lineWidth = 1; ctx.stroke();
    }
  });

  // routes, then helicopters over them
  snap.helicopters.forEach((c) => {
    const r = c.route;
    if (!r || r.status !== 'ok') return;
    ctx.save(); ctx.setLineDash([8, 5]); ctx.strokeStyle = '#333'; ctx.lineWidth = 1.5;
    ctx.beginPath();
    if (c.position && r.from_helicopter) ctx.moveTo(...P.px(c.position.lat, c.position.lon));
    else ctx.moveTo(...P.px(r.start.lat, r.start.lon));
    ctx.lineTo(...P.px(r.start.lat, r.start.lon));
    ctx.lineTo(...P.px(r.landing.lat, r.landing.lon));
    ctx.stroke(); ctx.restore();
  });
  snap.helicopters.forEach((c) => {
    if (!c.position) return;
    const v = VERDICT[c.verdict] || VERDICT.NO_DATA;
    const [x, y] = P.px(c.position.lat, c.position.lon);
    marker(ctx, x, y, v.shape, v.colour, 8);
    if (c.escape_heading_deg !== null && c.escape_heading_deg !== undefined) {
      const a = c.escape_heading_deg * Math.PI / 180, L = 40;
      const ex = x + L * Math.sin(a), ey = y - L * Math.cos(a);
      ctx.strokeStyle = v.colour; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(ex, ey);
      ctx.lineTo(ex - 9 * Math.sin(a - 0.5), ey + 9 * Math.cos(a - 0.5));
      ctx.moveTo(ex, ey); ctx.lineTo(ex - 9 * Math.sin(a + 0.5), ey + 9 * Math.cos(a + 0.5));
      ctx.stroke();
    }
    ctx.fillStyle = '#000'; ctx.font = 'bold 12px sans-serif';
    ctx.fillText(c.id + ' ' + v.label, x + 10, y + 4);
    ctx.font = '11px sans-serif';
  });
}

function legend() {
  const ul = $('legend');
  ul.textContent = '';
  for (const k of Object.keys(VERDICT)) {
    const li = document.createElement('li');
    const s = { triangle: '▲', circle: '●', square: '■', cross: '✖' }[VERDICT[k].shape];
    li.innerHTML = '<span class="sw"></span> ';
    li.firstChild.textContent = s;
    li.firstChild.style.color = VERDICT[k].colour;
    li.appendChild(document.createTextNode(VERDICT[k].label));
    ul.appendChild(li);
  }
  if (!snap) return;
  snap.bodies.forEach((b, i) => {
    const li = document.createElement('li');
    li.innerHTML = '<span class="sw">◯</span> ';
    li.firstChild.style.color = BODY_COLOURS[i % BODY_COLOURS.length];
    li.appendChild(document.createTextNode(b.name + ' pipeline (✕ expected landing, ● track)'));
    ul.appendChild(li);
  });
}

// ---- tables ----

function drawTables() {
  const h = altitude();
  const bt = $('bodies').tBodies[0];
  bt.textContent = '';
  for (const b of snap.bodies) {
    const tr = document.createElement('tr');
    tr.dataset.body = b.name;
    tr.appendChild(td(b.name));
    if (b.state !== 'ok') {
      tr.appendChild(td('NO DATA', 'v v-NO_DATA'));
      const why = td(b.reason || '');
      why.colSpan = 4;
      tr.appendChild(why);
    } else {
      const l = levelAt(b, h);
      tr.appendChild(td('ok, seq ' + b.seq + ', ' + fmtS(b.age_s) + ' old'));
      tr.appendChild(td(l ? l.state.replace('_', ' ') : 'not covered'));
      tr.appendChild(td(safeIn(b, l)));
      tr.appendChild(td(l && l.state === 'reached' ? fmtKm(l.radius_m) : '–'));
      tr.appendChild(td(b.expected_landing ? fmtLL(b.expected_landing.lat, b.expected_landing.lon) +
                        ' ' + landingIn(b) : '–'));
    }
    tr.appendChild(td(b.track ? (b.track.h_agl_m / 1000).toFixed(2) + ' km, ' + fmtS(b.track.age_s) + ' old'
                      : b.track_reason ? 'rejected: ' + b.track_reason : 'none'));
    bt.appendChild(tr);
  }
  const ht = $('helis').tBodies[0];
  ht.textContent = '';
  for (const c of snap.helicopters) {
    const tr = document.createElement('tr');
    tr.dataset.heli = c.id;
    const v = VERDICT[c.verdict] || VERDICT.NO_DATA;
    tr.appendChild(td(c.id));
    tr.appendChild(td(v.label, 'v v-' + (VERDICT[c.verdict] ? c.verdict : 'NO_DATA')));
    tr.appendChild(td(c.position ? fmtLL(c.position.lat, c.position.lon) + ', ' +
                      (c.position.h_agl_m / 1000).toFixed(2) + ' km' : 'unknown'));
    tr.appendChild(td(c.escape_heading_deg !== null && c.escape_heading_deg !== undefined
                      ? c.escape_heading_deg.toFixed(0) + '°' : '–'));
    const r = c.route;
    tr.appendChild(td(r ? (r.status === 'ok' ? 'heading ' + r.heading_deg.toFixed(0) + '°, arrive ' +
                           fmtS(r.arrive_time_s) + ' after deployment' : r.status.replace('_', ' '))
                      : c.route_reason ? 'rejected' : '–'));
    const why = c.reason ||
        c.bodies.filter((a) => a.verdict === 'AT_RISK').map((a) => a.body + ': ' + a.reason).join('; ');
    tr.appendChild(td(why));
    tr.appendChild(td(c.definition || '–')); // the definition the verdict used
    ht.appendChild(tr);
  }
  const nt = $('nodes').tBodies[0];
  nt.textContent = '';
  for (const n of snap.nodes) {
    const tr = document.createElement('tr');
    tr.dataset.node = n.node;
    tr.appendChild(td(n.node));
    tr.appendChild(td(n.lost ? 'LOST' : n.health, n.lost || n.health !== 'ok' ? 'v v-NO_DATA' : ''));
    tr.appendChild(td(n.heard_s_ago.toFixed(1) + ' s ago'));
    tr.appendChild(td(String(n.accepted)));
    tr.appendChild(td(n.rejected_total + (n.rejected.length ? ' (' +
                      n.rejected.map((r) => r.reason + ' ' + r.count).join(', ') + ')' : '')));
    tr.appendChild(td(n.detail));
    nt.appendChild(tr);
  }
}

// ---- charts: radius and safe time against altitude, per body ----

function drawCharts() {
  const box = $('charts');
  const h = altitude();
  snap.bodies.forEach((b, i) => {
    let fig = box.querySelector('figure[data-body="' + CSS.escape(b.name) + '"]');
    if (!fig) {
      fig = document.createElement('figure');
      fig.dataset.body = b.name;
      fig.innerHTML = '<figcaption></figcaption><canvas width="420" height="260"></canvas>';
      box.appendChild(fig);
    }
    fig.querySelector('figcaption').textContent = b.name + (b.state === 'ok' ? '' : ': NO DATA');
    const cv = fig.querySelector('canvas'), ctx = cv.getContext('2d');
    cv.setAttribute('aria-label', b.name + ': radius and safe time against altitude');
    ctx.clearRect(0, 0, cv.width, cv.height);
    const reached = (b.levels || []).filter((l) => l.state === 'reached');
    if (b.state !== 'ok' || reached.length === 0) {
      ctx.fillStyle = '#000'; ctx.font = 'bold 28px sans-serif';
      ctx.fillText('NO DATA', 140, 140);
      return;
    }
    const col = BODY_COLOURS[i % BODY_COLOURS.length];
    const hmax = Math.max(...reached.map((l) => l.h_agl_m)), hmin = 0;
    const rmax = Math.max(...reached.map((l) => l.radius_m)) || 1;
    const tmax = Math.max(...reached.map((l) => l.safe_time_s)) || 1;
    const L = 50, R = cv.width - 50, T = 14, B = cv.height - 36;
    const y = (a) => B - (a - hmin) / (hmax - hmin || 1) * (B - T);
    ctx.strokeStyle = '#000'; ctx.lineWidth = 1; ctx.strokeRect(L, T, R - L, B - T);
    ctx.font = '11px sans-serif'; ctx.fillStyle = '#000';
    ctx.fillText((hmax / 1000).toFixed(1) + ' km', 2, T + 8);
    ctx.fillText('0', L - 12, B);
    ctx.fillText('altitude', 2, (T + B) / 2);
    ctx.fillText('radius (solid) 0 … ' + (rmax / 1000).toFixed(1) + ' km', L, B + 14);
    ctx.fillText('safe time (dashed) 0 … ' + tmax.toFixed(0) + ' s after deployment', L, B + 28);
    const line = (f, max, dash) => {
      ctx.save(); ctx.setLineDash(dash); ctx.strokeStyle = col; ctx.lineWidth = 2.5;
      ctx.beginPath();
      reached.forEach((l, k) => {
        const X = L + f(l) / max * (R - L), Y = y(l.h_agl_m);
        if (k) ctx.lineTo(X, Y); else ctx.moveTo(X, Y);
      });
      ctx.stroke(); ctx.restore();
    };
    line((l) => l.radius_m, rmax, []);
    line((l) => l.safe_time_s, tmax, [6, 4]);
    ctx.strokeStyle = '#D55E00'; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(L, y(h)); ctx.lineTo(R, y(h)); ctx.stroke();
  });
}

// ---- status, banner ----

function drawStatus() {
  const nd = $('nodata'), why = [];
  const linkAge = (performance.now() - lastEventMs) / 1000;
  if (!snap) why.push('no snapshot from the display yet');
  else {
    if (linkAge > STALE_LINK_S) why.push('display not heard for ' + linkAge.toFixed(0) + ' s');
    why.push(...snap.no_data_reasons);
  }
  nd.hidden = why.length === 0;
  $('nodata-why').textContent = why.join('; ');
  if (!snap) return;
  $('status').textContent = 'snapshot ' + snap.seq + ', received ' +
      ((performance.now() - recvMs) / 1000).toFixed(1) + ' s ago; newest pipeline ' +
      (snap.data_age_s === null ? 'none' : fmtS(snap.data_age_s) + ' old') +
      '; clock ' + snap.clock.desc + ', now ' + new Date(nowUtc() * 1000).toISOString().slice(11, 19) + ' UTC';
}

function redraw() {
  if (snap) {
    drawTables();
    drawMap();
    drawCharts();
  }
  drawStatus();
}

function take(s) {
  const first = !snap;
  snap = s;
  recvMs = lastEventMs = performance.now();
  const a = $('alt');
  a.step = String(s.mission.level_step_m || 100);
  let top = 0;
  for (const b of s.bodies) for (const l of (b.levels || [])) top = Math.max(top, l.h_agl_m);
  if (top > 0) a.max = String(top);
  if (userAlt === null) a.value = String(s.mission.working_h_agl_m);
  $('alt-out').textContent = (altitude() / 1000).toFixed(1) + ' km';
  $('mission').textContent = '— ' + s.mission.name;
  if (first) legend();
  redraw();
}

function onAlt() {
  userAlt = altitude();
  $('alt-out').textContent = (userAlt / 1000).toFixed(1) + ' km';
  redraw();
}

$('alt').addEventListener('input', onAlt);
$('alt-down').addEventListener('click', () => { $('alt').stepDown(); onAlt(); });
$('alt-up').addEventListener('click', () => { $('alt').stepUp(); onAlt(); });
$('alt-work').addEventListener('click', () => {
  if (snap) { $('alt').value = String(snap.mission.working_h_agl_m); onAlt(); }
});
$('map').addEventListener('keydown', (e) => { // arrow keys on the map move the altitude too
  if (e.key === 'ArrowUp' || e.key === 'PageUp') { $('alt').stepUp(); onAlt(); e.preventDefault(); }
  if (e.key === 'ArrowDown' || e.key === 'PageDown') { $('alt').stepDown(); onAlt(); e.preventDefault(); }
});

legend();
fetch('state.json').then((r) => (r.ok ? r.json() : null)).then((s) => { if (s && !snap) take(s); })
  .catch(() => {});
const es = new EventSource('events');
es.addEventListener('snapshot', (e) => { try { take(JSON.parse(e.data)); } catch (err) { /* next one */ } });
es.addEventListener('heartbeat', () => { lastEventMs = performance.now(); });
setInterval(() => { if (snap) { drawTables(); drawStatus(); } else drawStatus(); }, 500);
