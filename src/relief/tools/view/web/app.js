// relief view: the page. Plain JavaScript, no dependencies; it talks only to its own server through
// the API in docs/view_api.md. The page's view state (camera and controls) lives in the URL's hash,
// so a copied URL reopens the same view.
'use strict';
(() => {
  const $ = (id) => document.getElementById(id);

  // ---- the state fields -------------------------------------------------------------------------
  const VECTORS = ['look_from', 'look_at', 'up'];
  const CAMERA = [...VECTORS, 'fov'];
  const CONTROLS = ['normal_maps', 'normal_map_convention', 'shading_normals', 'spp', 'env', 'aov',
    'exposure', 'tonemap'];
  const URL_FIELDS = [...CAMERA, ...CONTROLS];
  // A/B compares settings at the same camera: everything but the camera and the sample count.
  const AB_FIELDS = ['normal_maps', 'normal_map_convention', 'shading_normals', 'env', 'aov', 'exposure',
    'tonemap'];
  const ENUMS = {
    normal_maps: ['on', 'off'],
    normal_map_convention: ['file', 'opengl', 'directx'],
    shading_normals: ['matte', 'schussler', 'flip', 'chiang', 'estevez'],
    aov: ['beauty', 'normal', 'geometric_normal', 'tangent', 'bitangent', 'uv', 'albedo', 'depth'],
    tonemap: ['clamp', 'aces', 'reinhard'],
  };
  const AB_PRESETS = {
    normal_maps: [{ normal_maps: 'on' }, { normal_maps: 'off' }],
    shading_normals: [{ shading_normals: 'matte' }, { shading_normals: 'flip' }],
    normal_map_convention: [{ normal_map_convention: 'opengl' }, { normal_map_convention: 'directx' }],
  };

  let state = null;        // the page's view state: URL_FIELDS
  let status = null;       // the last /api/status (or POST response)
  let ready = false;       // the URL's state has been sent: frames may be shown
  const ab = { A: null, B: null, side: null };

  // ---- small helpers ----------------------------------------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const mul = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const len = (a) => Math.sqrt(dot(a, a));
  const norm = (a) => { const l = len(a); return l > 0 ? mul(a, 1 / l) : a; };
  const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));
  // Rodrigues: v rotated by angle (radians) about the unit axis a.
  function rotate(v, a, angle) {
    const c = Math.cos(angle), s = Math.sin(angle);
    return add(add(mul(v, c), mul(cross(a, v), s)), mul(a, dot(a, v) * (1 - c)));
  }
  // Camera numbers are kept at 7 significant digits, the precision the URL carries, so the URL and
  // what was sent to the server are the same numbers.
  const round7 = (x) => Number(x.toPrecision(7));
  const fmt = (x) => String(x);

  function pick(obj, keys) {
    const out = {};
    for (const k of keys) if (obj && obj[k] !== undefined) out[k] = Array.isArray(obj[k]) ? obj[k].slice() : obj[k];
    return out;
  }

  // ---- the URL ----------------------------------------------------------------------------------
  const enc = (s) => encodeURIComponent(s).replace(/%2C/gi, ',').replace(/%3A/gi, ':');
  function encodeSet(set) {
    return Object.keys(set).filter((k) => AB_FIELDS.includes(k)).map((k) => k + ':' + String(set[k])).join(';');
  }
  function decodeSet(text, errors) {
    const set = {};
    for (const part of text.split(';')) {
      const i = part.indexOf(':');
      if (i <= 0) continue;
      const k = part.slice(0, i), v = part.slice(i + 1);
      const parsed = parseField(k, v);
      if (AB_FIELDS.includes(k) && parsed !== undefined) set[k] = parsed; else errors.push('ab ' + part);
    }
    return Object.keys(set).length ? set : null;
  }
  function writeURL() {
    if (!state) return;
    const parts = [];
    for (const k of URL_FIELDS) {
      const v = state[k];
      if (v === undefined || v === null) continue;
      parts.push(k + '=' + enc(Array.isArray(v) ? v.map(fmt).join(',') : String(v)));
    }
    if (ab.A) parts.push('ab_a=' + enc(encodeSet(ab.A)));
    if (ab.B) parts.push('ab_b=' + enc(encodeSet(ab.B)));
    if (ab.side) parts.push('ab=' + ab.side);
    const hash = '#' + parts.join('&');
    if (location.hash !== hash) history.replaceState(null, '', hash);
  }
  // One field from its URL text; undefined when it is not a valid value.
  function parseField(k, raw) {
    if (VECTORS.includes(k)) {
      const v = raw.split(',').map((s) => (s.trim() === '' ? NaN : Number(s)));
      return v.length === 3 && v.every(Number.isFinite) ? v : undefined;
    }
    if (k === 'fov' || k === 'exposure') {
      const x = raw.trim() === '' ? NaN : Number(raw);
      return Number.isFinite(x) ? x : undefined;
    }
    if (k === 'spp') {
      const x = Number(raw);
      return /^[0-9]+$/.test(raw) && Number.isSafeInteger(x) && x >= 1 ? x : undefined;
    }
    if (k === 'env') return /^(scene|sky|white|[-+0-9.eE]+,[-+0-9.eE]+,[-+0-9.eE]+)$/.test(raw) ? raw : undefined;
    if (ENUMS[k]) return ENUMS[k].includes(raw) ? raw : undefined;
    return undefined;
  }
  function parseURL() {
    const params = new URLSearchParams(location.hash.replace(/^#/, ''));
    const fields = {}, errors = [];
    for (const k of URL_FIELDS) {
      if (!params.has(k)) continue;
      const v = parseField(k, params.get(k));
      if (v === undefined) errors.push(k + '=' + params.get(k)); else fields[k] = v;
    }
    const abState = {
      A: params.has('ab_a') ? decodeSet(params.get('ab_a'), errors) : null,
      B: params.has('ab_b') ? decodeSet(params.get('ab_b'), errors) : null,
      side: ['A', 'B'].includes(params.get('ab')) ? params.get('ab') : null,
    };
    return { fields, errors, ab: abState };
  }

  // ---- talking to the server --------------------------------------------------------------------
  function showError(msg) { const e = $('error'); e.textContent = msg; e.hidden = false; }
  function clearError() { $('error').hidden = true; }

  async function api(method, path, body) {
    const init = { method, cache: 'no-store', headers: {} };
    if (body !== undefined) { init.body = JSON.stringify(body); init.headers['Content-Type'] = 'application/json'; }
    const r = await fetch(path, init);
    let json = null;
    try { json = await r.json(); } catch (e) { json = null; }
    return { ok: r.ok, code: r.status, json };
  }

  // State changes are merged into one pending body and sent at most once per animation frame, one
  // request at a time: a drag sends the latest camera, never a backlog.
  let pending = null, inFlight = false, flushTimer = null, postsStarted = 0, postsDone = 0;
  function sendState(fields) {
    pending = Object.assign(pending || {}, fields);
    scheduleFlush();
  }
  function scheduleFlush() {
    if (flushTimer !== null) return;
    // requestAnimationFrame paces the requests; the timer covers a hidden tab (no frames there).
    const go = () => { clearTimeout(flushTimer); flushTimer = null; flush(); };
    flushTimer = setTimeout(go, 100);
    requestAnimationFrame(() => { if (flushTimer !== null) go(); });
  }
  async function flush() {
    if (inFlight || !pending) return;
    const body = pending;
    pending = null;
    inFlight = true;
    postsStarted++;
    try {
      const r = await api('POST', '/api/state', body);
      if (r.code === 429) {
        pending = Object.assign(body, pending || {});
        await new Promise((res) => setTimeout(res, 150));
      } else if (!r.ok) {
        showError('state rejected: ' + (r.json && r.json.error ? r.json.error : 'HTTP ' + r.code));
        resyncSoon = true;
      } else {
        clearError();
        onStatus(r.json, false);
      }
    } catch (e) {
      pending = Object.assign(body, pending || {});
      showError('cannot reach the relief view server');
      await new Promise((res) => setTimeout(res, 500));
    } finally {
      inFlight = false;
      postsDone++;
      if (pending) scheduleFlush();
    }
  }
  let resyncSoon = false;   // after a rejected state: take the server's state on the next poll
  const quiet = () => !inFlight && !pending && postsStarted === postsDone && !drag && wheelTimer === null;

  async function poll() {
    const startedAt = postsStarted;
    const wasQuiet = quiet();
    try {
      const r = await api('GET', '/api/status');
      if (r.ok && r.json) {
        clearErrorIfConnection();
        // The status may adopt the server's state only if no state change of ours crossed it.
        onStatus(r.json, wasQuiet && quiet() && startedAt === postsStarted);
      }
    } catch (e) {
      showError('cannot reach the relief view server');
      connectionLost = true;
    }
    const busy = status && (status.running || status.preview);
    setTimeout(poll, busy ? 100 : 300);
  }
  let connectionLost = false;
  function clearErrorIfConnection() { if (connectionLost) { connectionLost = false; clearError(); } }

  // ---- status -----------------------------------------------------------------------------------
  // Equal up to float precision (the server keeps single-precision numbers).
  function close(x, y) {
    if (Array.isArray(x)) return Array.isArray(y) && x.length === y.length && x.every((v, i) => close(v, y[i]));
    if (typeof x === 'number') return typeof y === 'number' && Math.abs(x - y) <= 1e-6 * Math.max(1, Math.abs(x));
    return x === y;
  }
  function sameState(a, b) {
    return URL_FIELDS.every((k) => a[k] === undefined || b[k] === undefined || close(a[k], b[k]));
  }

  function onStatus(s, mayAdoptState) {
    if (!s || typeof s !== 'object') return;
    const prev = status;
    status = s;
    if (!ready) return;
    if (s.state && mayAdoptState && (resyncSoon || !sameState(state, s.state))) {
      // Someone else (another tab, a script) changed the view: follow it.
      resyncSoon = false;
      state = Object.assign(state, pick(s.state, URL_FIELDS));
      if (ab.side && !matchesSet(ab[ab.side])) ab.side = null;
      showControls();
      writeURL();
    }
    showStatus(s, prev);
    if (s.frame !== shownFrame) requestFrame();
  }

  const fmtRate = (x) => {
    if (typeof x !== 'number' || !Number.isFinite(x)) return '–';
    if (x >= 1e9) return (x / 1e9).toFixed(2) + ' G samples/s';
    if (x >= 1e6) return (x / 1e6).toFixed(2) + ' M samples/s';
    if (x >= 1e3) return (x / 1e3).toFixed(1) + ' k samples/s';
    return x.toFixed(0) + ' samples/s';
  };
  const fmtTime = (t) => {
    if (typeof t !== 'number' || !Number.isFinite(t)) return '–';
    if (t < 60) return t.toFixed(1) + ' s';
    const m = Math.floor(t / 60), sec = Math.round(t - 60 * m);
    if (m < 60) return m + ' min ' + String(sec).padStart(2, '0') + ' s';
    return Math.floor(m / 60) + ' h ' + String(m % 60).padStart(2, '0') + ' min';
  };

  let lastDiag = '', lastSize = '';
  function showStatus(s, prev) {
    $('spp').textContent = s.spp;
    $('target-spp').textContent = s.target_spp;
    $('progress-bar').style.width = (s.target_spp > 0 ? clamp(100 * s.spp / s.target_spp, 0, 100) : 0) + '%';
    $('rate').textContent = s.running || s.spp > 0 ? fmtRate(s.samples_per_second) : '–';
    $('eta').textContent = s.running ? fmtTime(s.eta_seconds) : '–';
    $('resolution').textContent = s.width + ' × ' + s.height;
    const pill = $('run-state');
    const done = !s.running && s.spp >= s.target_spp;
    pill.textContent = s.preview ? 'preview' : s.running ? 'rendering' : done ? 'done' : 'stopped';
    pill.className = 'pill ' + (s.running || s.preview ? 'running' : done ? 'done' : 'stopped');
    $('btn-stop').disabled = !s.running;
    $('btn-continue').disabled = !!s.running;
    const cmd = $('command');
    if (cmd.textContent !== s.command) cmd.textContent = s.command || '';
    if (s.scene) {
      $('scene-name').textContent = s.scene.name || '';
      $('scene-stats').textContent = s.scene.meshes + ' mesh' + (s.scene.meshes === 1 ? '' : 'es') + ', ' +
        s.scene.triangles + ' triangles';
    }
    const size = s.width + 'x' + s.height;
    if (size !== lastSize) { lastSize = size; layout(); }
    const diag = JSON.stringify([s.normal_maps, s.tangent_check]);
    if (diag !== lastDiag) { lastDiag = diag; showDiagnostics(s.normal_maps || [], s.tangent_check); }
    if (inspected && prev && s.frame !== prev.frame && !s.preview) reinspectSoon();
  }

  // ---- frames -----------------------------------------------------------------------------------
  const img = $('frame');
  let shownFrame = null, frameBusy = false, frameURL = null;
  async function requestFrame() {
    if (frameBusy || !ready) return;
    frameBusy = true;
    const wanted = status ? status.frame : null;
    try {
      const r = await fetch('/api/frame.png', { cache: 'no-store' });
      if (r.ok) {
        const blob = await r.blob();
        const url = URL.createObjectURL(blob);
        const probe = new Image();
        probe.src = url;
        await probe.decode();
        const hf = r.headers.get('X-Relief-Frame');
        const hs = r.headers.get('X-Relief-Spp');
        img.src = url;
        if (frameURL) URL.revokeObjectURL(frameURL);
        frameURL = url;
        shownFrame = hf !== null && hf !== '' ? Number(hf) : wanted;
        img.dataset.frame = String(shownFrame);
        img.dataset.spp = hs !== null ? hs : '';
        img.dataset.width = String(probe.naturalWidth);
        img.dataset.height = String(probe.naturalHeight);
        // Full-resolution frames enlarged by a whole factor keep hard pixel edges; previews are smooth.
        const full = status && probe.naturalWidth === status.width;
        img.classList.toggle('pixelated', !!full && displayScale >= 2);
      } else if (r.status === 429) {
        await new Promise((res) => setTimeout(res, 100));
      }
    } catch (e) {
      /* the next status poll retries */
    } finally {
      frameBusy = false;
    }
    if (status && status.frame !== shownFrame && status.frame !== wanted) setTimeout(requestFrame, 0);
    else if (status && status.frame !== shownFrame && wanted === null) setTimeout(requestFrame, 50);
  }

  // The image is fitted into the viewport, by a whole factor when it is enlarged.
  const viewport = $('viewport'), box = $('frame-box');
  let displayScale = 1;
  function layout() {
    if (!status) return;
    const w = status.width, h = status.height;
    const availW = Math.max(50, viewport.clientWidth - 24), availH = Math.max(50, viewport.clientHeight - 24);
    let s = Math.min(availW / w, availH / h);
    if (s >= 1) s = Math.floor(s);
    displayScale = s;
    box.style.width = (w * s) + 'px';
    box.style.height = (h * s) + 'px';
    img.classList.toggle('pixelated', s >= 2 && img.dataset.width === String(w));
    placeMarker();
  }
  new ResizeObserver(layout).observe(viewport);

  // ---- controls ---------------------------------------------------------------------------------
  const fmtEV = (x) => (Number(x) > 0 ? '+' : '') + String(Number(Number(x).toFixed(2))) + ' EV';
  function showControls() {
    $('aov').value = state.aov;
    $('exposure').value = state.exposure;
    $('exposure-value').textContent = fmtEV(state.exposure);
    $('tonemap').value = state.tonemap;
    $('normal_maps').checked = state.normal_maps !== 'off';
    $('normal_map_convention').value = state.normal_map_convention;
    $('shading_normals').value = state.shading_normals;
    const env = $('env');
    if (state.env !== undefined && ![...env.options].some((o) => o.value === state.env)) {
      const o = document.createElement('option');
      o.value = state.env;
      o.textContent = 'colour ' + state.env;
      env.appendChild(o);
    }
    env.value = state.env;
    $('spp-target').value = state.spp;
    showAB();
  }

  function setField(k, v) {
    state[k] = v;
    if (ab.side && !matchesSet(ab[ab.side])) ab.side = null;
    showAB();
    writeURL();
    sendState({ [k]: v });
  }

  function bindControls() {
    $('aov').addEventListener('change', (e) => setField('aov', e.target.value));
    $('tonemap').addEventListener('change', (e) => setField('tonemap', e.target.value));
    $('exposure').addEventListener('input', (e) => {
      const x = Number(e.target.value);
      $('exposure-value').textContent = fmtEV(x);
      setField('exposure', x);
    });
    $('normal_maps').addEventListener('change', (e) => setField('normal_maps', e.target.checked ? 'on' : 'off'));
    $('normal_map_convention').addEventListener('change', (e) => setField('normal_map_convention', e.target.value));
    $('shading_normals').addEventListener('change', (e) => setField('shading_normals', e.target.value));
    $('env').addEventListener('change', (e) => setField('env', e.target.value));
    $('spp-target').addEventListener('change', (e) => {
      const x = Number(e.target.value);
      if (Number.isSafeInteger(x) && x >= 1) setField('spp', x); else e.target.value = state.spp;
    });
    $('btn-stop').addEventListener('click', async () => {
      const r = await api('POST', '/api/stop');
      if (r.ok) onStatus(r.json, false);
    });
    $('btn-continue').addEventListener('click', async () => {
      const r = await api('POST', '/api/continue');
      if (r.ok) onStatus(r.json, false);
    });
    $('copy-command').addEventListener('click', async () => {
      const text = $('command').textContent;
      try {
        await navigator.clipboard.writeText(text);
      } catch (e) {
        const range = document.createRange();
        range.selectNodeContents($('command'));
        const sel = getSelection();
        sel.removeAllRanges();
        sel.addRange(range);
        document.execCommand('copy');
      }
      $('copy-command').textContent = 'Copied';
      setTimeout(() => { $('copy-command').textContent = 'Copy'; }, 1200);
    });
    // A/B
    $('ab-preset').addEventListener('change', (e) => {
      const p = AB_PRESETS[e.target.value];
      e.target.value = '';
      if (!p) return;
      ab.A = Object.assign({}, p[0]);
      ab.B = Object.assign({}, p[1]);
      applySide('A');
    });
    $('ab-store-a').addEventListener('click', () => { ab.A = pick(state, AB_FIELDS); ab.side = 'A'; showAB(); writeURL(); });
    $('ab-store-b').addEventListener('click', () => { ab.B = pick(state, AB_FIELDS); ab.side = 'B'; showAB(); writeURL(); });
    $('ab-show-a').addEventListener('click', () => applySide('A'));
    $('ab-show-b').addEventListener('click', () => applySide('B'));
    $('ab-toggle').addEventListener('click', toggleAB);
    // A URL pasted into this tab changes only the hash (no reload): apply it as on load.
    window.addEventListener('hashchange', () => {
      if (!ready) return;
      const fromURL = parseURL();
      if (fromURL.errors.length) showError('ignored from the URL: ' + fromURL.errors.join(', '));
      const changed = {};
      for (const [k, v] of Object.entries(fromURL.fields)) {
        if (!close(state[k], v)) changed[k] = v;
      }
      Object.assign(state, fromURL.fields);
      ab.A = fromURL.ab.A;
      ab.B = fromURL.ab.B;
      ab.side = fromURL.ab.side && matchesSet(ab[fromURL.ab.side]) ? fromURL.ab.side : null;
      showControls();
      writeURL();
      if (Object.keys(changed).length) sendState(Object.assign(changed, { preview: false }));
    });
    document.addEventListener('keydown', (e) => {
      if (e.target && ['INPUT', 'SELECT', 'TEXTAREA'].includes(e.target.tagName)) return;
      if (e.key === 'b' && !e.ctrlKey && !e.metaKey && !e.altKey) toggleAB();
    });
  }

  // ---- A/B --------------------------------------------------------------------------------------
  const matchesSet = (set) => !!set && Object.keys(set).every((k) => state[k] === set[k]);
  function toggleAB() {
    if (!ab.A || !ab.B) return;
    applySide(ab.side === 'A' ? 'B' : 'A');
  }
  function applySide(side) {
    const set = ab[side];
    if (!set) return;
    ab.side = side;
    const changed = {};
    for (const k of Object.keys(set)) if (state[k] !== set[k]) changed[k] = set[k];
    Object.assign(state, set);
    showControls();
    writeURL();
    if (Object.keys(changed).length) sendState(changed);
  }
  const describe = (k, v) => ({
    normal_maps: 'normal maps ' + v, normal_map_convention: 'convention ' + v, shading_normals: v,
    env: 'env ' + v, aov: 'AOV ' + v, exposure: v + ' EV', tonemap: 'tone map ' + v,
  }[k] || k + ' ' + v);
  function showAB() {
    const both = !!(ab.A && ab.B);
    $('ab-show-a').disabled = !ab.A;
    $('ab-show-b').disabled = !ab.B;
    $('ab-toggle').disabled = !both;
    $('ab-show-a').classList.toggle('active', ab.side === 'A');
    $('ab-show-b').classList.toggle('active', ab.side === 'B');
    const el = $('ab-diff');
    if (!ab.A && !ab.B) { el.textContent = 'Set A and B, or pick a preset; the camera stays.'; return; }
    const keys = AB_FIELDS.filter((k) => (ab.A && k in ab.A) || (ab.B && k in ab.B));
    const diff = keys.filter((k) => !ab.A || !ab.B || ab.A[k] !== ab.B[k]);
    const side = (set) => (set ? diff.filter((k) => k in set).map((k) => describe(k, set[k])).join(', ') || 'same' : 'not set');
    el.textContent = 'A: ' + side(ab.A) + ' · B: ' + side(ab.B);
  }

  // ---- camera: orbit, pan, dolly ----------------------------------------------------------------
  const ORBIT_RAD_PER_PX = 0.008;
  function cameraFrame() {
    const off = sub(state.look_from, state.look_at);
    const r = Math.max(len(off), 1e-9);
    const up = norm(state.up);
    const forward = mul(off, -1 / r);
    let right = cross(forward, up);
    if (len(right) < 1e-9) right = cross(forward, Math.abs(forward[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
    right = norm(right);
    return { off, r, up, forward, right, camUp: cross(right, forward) };
  }
  function orbit(dx, dy) {
    const f = cameraFrame();
    let off = rotate(f.off, f.up, -dx * ORBIT_RAD_PER_PX);
    const dir = mul(off, 1 / f.r);
    const theta = Math.acos(clamp(dot(dir, f.up), -1, 1));
    const next = clamp(theta - dy * ORBIT_RAD_PER_PX, 0.01, Math.PI - 0.01);
    const axis = cross(f.up, dir);
    if (len(axis) > 1e-9) off = rotate(off, norm(axis), next - theta);
    state.look_from = add(state.look_at, off);
  }
  function pan(dx, dy) {
    const f = cameraFrame();
    const fov = state.fov > 0 && state.fov < 180 ? state.fov : 45;
    const h = Math.max(1, box.clientHeight);
    const s = 2 * f.r * Math.tan(fov * Math.PI / 360) / h;   // world units per screen pixel at look_at
    const d = add(mul(f.right, -dx * s), mul(f.camUp, dy * s));
    state.look_from = add(state.look_from, d);
    state.look_at = add(state.look_at, d);
  }
  function dolly(factor) {
    const f = cameraFrame();
    const r = Math.max(f.r * factor, 1e-4);
    state.look_from = add(state.look_at, mul(f.off, r / f.r));
  }
  function sendCamera(preview) {
    for (const k of VECTORS) state[k] = state[k].map(round7);
    writeURL();
    sendState({ look_from: state.look_from, look_at: state.look_at, up: state.up, preview });
  }

  // Pointer input: mouse (left orbit, right / middle / shift pan), pen, touch (one finger orbit, two
  // fingers pinch = dolly and move = pan). A press that does not move is a click: inspect the pixel.
  const pointers = new Map();
  let drag = null, wheelTimer = null;
  const CLICK_SLOP_PX = 4;
  function pinchGeometry() {
    const [a, b] = [...pointers.values()];
    return { cx: (a.x + b.x) / 2, cy: (a.y + b.y) / 2, d: Math.max(1, Math.hypot(a.x - b.x, a.y - b.y)) };
  }
  function bindCamera() {
    viewport.addEventListener('contextmenu', (e) => e.preventDefault());
    viewport.addEventListener('pointerdown', (e) => {
      if (!ready) return;
      e.preventDefault();   // (no text selection, no native image drag; so move the focus by hand)
      if (document.activeElement && document.activeElement !== document.body) document.activeElement.blur();
      try { viewport.setPointerCapture(e.pointerId); } catch (err) { /* synthetic pointer */ }
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (e.pointerType === 'touch' && pointers.size === 2) {
        drag = Object.assign({ mode: 'pinch', moved: true }, pinchGeometry());
        return;
      }
      if (pointers.size > 1) return;
      let mode = 'orbit';
      if (e.button === 2 || e.button === 1 || e.shiftKey) mode = 'pan';
      drag = { mode, startX: e.clientX, startY: e.clientY, lastX: e.clientX, lastY: e.clientY, moved: false };
    });
    viewport.addEventListener('pointermove', (e) => {
      if (!drag || !pointers.has(e.pointerId)) return;
      pointers.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (drag.mode === 'pinch') {
        if (pointers.size < 2) return;
        const g = pinchGeometry();
        dolly(drag.d / g.d);
        pan(g.cx - drag.cx, g.cy - drag.cy);
        Object.assign(drag, g);
        sendCamera(true);
        return;
      }
      if (!drag.moved) {
        if (Math.hypot(e.clientX - drag.startX, e.clientY - drag.startY) < CLICK_SLOP_PX) return;
        drag.moved = true;
        viewport.classList.add('dragging');
      }
      const dx = e.clientX - drag.lastX, dy = e.clientY - drag.lastY;
      drag.lastX = e.clientX;
      drag.lastY = e.clientY;
      if (drag.mode === 'orbit') orbit(dx, dy); else pan(dx, dy);
      sendCamera(true);
    });
    const end = (e) => {
      if (!pointers.has(e.pointerId)) return;
      pointers.delete(e.pointerId);
      if (!drag) return;
      if (drag.mode === 'pinch') {
        if (pointers.size === 1) {
          // One finger stays: it goes on orbiting from where it is.
          const [p] = [...pointers.values()];
          drag = { mode: 'orbit', startX: p.x, startY: p.y, lastX: p.x, lastY: p.y, moved: true };
          return;
        }
      } else if (!drag.moved && e.type === 'pointerup') {
        inspectAtClient(e.clientX, e.clientY);
      }
      if (pointers.size === 0) {
        const moved = drag.moved;
        drag = null;
        viewport.classList.remove('dragging');
        if (moved) sendCamera(false);
      }
    };
    viewport.addEventListener('pointerup', end);
    viewport.addEventListener('pointercancel', end);
    viewport.addEventListener('wheel', (e) => {
      if (!ready) return;
      e.preventDefault();
      const unit = e.deltaMode === 1 ? 0.05 : e.deltaMode === 2 ? 1 : 0.0015;
      dolly(Math.exp(clamp(e.deltaY * unit, -1, 1)));
      sendCamera(true);
      clearTimeout(wheelTimer);
      wheelTimer = setTimeout(() => { wheelTimer = null; sendCamera(false); }, 250);
    }, { passive: false });
  }

  // ---- pixel inspector --------------------------------------------------------------------------
  // JSON numbers keep the server's text (%.9g) where the browser offers the source text to a
  // reviver; elsewhere they print as JavaScript's shortest round trip of the same double.
  class Num {
    constructor(value, raw) { this.value = value; this.raw = raw; }
    toString() { return this.raw; }
    valueOf() { return this.value; }
  }
  function parseJSONRaw(text) {
    return JSON.parse(text, function (key, value, context) {
      if (typeof value === 'number') {
        return new Num(value, context && typeof context.source === 'string' ? context.source : String(value));
      }
      return value;
    });
  }
  let inspected = null, inspectTimer = null, inspectBusy = false;
  function inspectAtClient(cx, cy) {
    if (!status) return;
    const rect = img.getBoundingClientRect();
    if (cx < rect.left || cy < rect.top || cx >= rect.right || cy >= rect.bottom) return;
    const x = clamp(Math.floor((cx - rect.left) / rect.width * status.width), 0, status.width - 1);
    const y = clamp(Math.floor((cy - rect.top) / rect.height * status.height), 0, status.height - 1);
    inspected = { x, y };
    placeMarker();
    inspect();
  }
  function reinspectSoon() {
    if (inspectTimer !== null) return;
    inspectTimer = setTimeout(() => { inspectTimer = null; inspect(); }, 400);
  }
  async function inspect() {
    if (!inspected) return;
    if (inspectBusy) { reinspectSoon(); return; }
    inspectBusy = true;
    const { x, y } = inspected;
    try {
      const r = await fetch('/api/inspect?x=' + x + '&y=' + y, { cache: 'no-store' });
      const text = await r.text();
      if (r.ok) showInspector(parseJSONRaw(text));
      else if (r.status !== 429) showError('inspect: ' + text.slice(0, 200));
    } catch (e) {
      /* shown by the status poll */
    } finally {
      inspectBusy = false;
    }
  }
  function placeMarker() {
    const m = $('marker');
    if (!inspected || !status) { m.hidden = true; return; }
    const s = displayScale, size = Math.max(5, s);
    m.style.width = size + 'px';
    m.style.height = size + 'px';
    m.style.left = ((inspected.x + 0.5) * s - size / 2) + 'px';
    m.style.top = ((inspected.y + 0.5) * s - size / 2) + 'px';
    m.hidden = false;
  }
  const isPlain = (v) => v !== null && typeof v === 'object' && !Array.isArray(v) && !(v instanceof Num);
  function valueText(v) {
    if (v === null) return 'null';
    if (Array.isArray(v)) return v.map(valueText).join(', ');
    return String(v);
  }
  // Linear RGB (display swatch only) to an sRGB CSS colour.
  function swatchColour(rgb, encodeVector) {
    const c = rgb.slice(0, 3).map((v) => {
      let x = Number(v);
      if (encodeVector) return clamp(x * 0.5 + 0.5, 0, 1);
      x = clamp(x, 0, 1);
      return x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055;
    });
    return 'rgb(' + c.map((x) => Math.round(255 * x)).join(',') + ')';
  }
  const VECTOR_SWATCH = ['normal', 'shading_normal', 'geometric_normal', 'tangent', 'bitangent',
    'aovs.normal', 'aovs.geometric_normal', 'aovs.tangent', 'aovs.bitangent', 'normal_map.decoded'];
  const COLOUR_SWATCH = ['radiance', 'aovs.albedo'];
  function showInspector(data) {
    const body = $('inspector').tBodies[0];
    const rows = document.createDocumentFragment();
    const addRow = (label, path, v, cls) => {
      const tr = document.createElement('tr');
      if (cls) tr.className = cls;
      const th = document.createElement('th');
      th.textContent = label;
      tr.appendChild(th);
      const td = document.createElement('td');
      if (path !== null) {
        if (Array.isArray(v) && v.length >= 3 && (VECTOR_SWATCH.includes(path) || COLOUR_SWATCH.includes(path))) {
          const sw = document.createElement('span');
          sw.className = 'swatch';
          sw.style.background = swatchColour(v, VECTOR_SWATCH.includes(path));
          td.appendChild(sw);
        }
        const span = document.createElement('span');
        span.className = 'value';
        span.dataset.field = path;
        span.id = 'inspect-' + path.replace(/\./g, '-');
        span.textContent = valueText(v);
        td.appendChild(span);
      }
      tr.appendChild(td);
      rows.appendChild(tr);
    };
    const walk = (obj, prefix, depth) => {
      for (const k of Object.keys(obj)) {
        const v = obj[k], path = prefix ? prefix + '.' + k : k;
        if (isPlain(v)) {
          addRow(k, null, null, 'group' + (depth ? ' sub' : ''));
          walk(v, path, depth + 1);
        } else {
          addRow(k, path, v, depth ? 'sub' : '');
        }
      }
    };
    walk(data, '', 0);
    body.replaceChildren(rows);
    $('inspector').hidden = false;
    $('inspect-hint').textContent = 'pixel (' + valueText(data.x) + ', ' + valueText(data.y) + ')' +
      (data.hit === false ? ': no surface' : '');
  }

  // ---- normal-map diagnostics -------------------------------------------------------------------
  function kvTable(pairs) {
    const t = document.createElement('table');
    t.className = 'kv';
    const b = document.createElement('tbody');
    for (const [k, v, field] of pairs) {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.textContent = k;
      const td = document.createElement('td');
      td.textContent = v;
      if (field) td.dataset.diag = field;
      tr.append(th, td);
      b.appendChild(tr);
    }
    t.appendChild(b);
    return t;
  }
  const fixed = (x, n) => (typeof x === 'number' ? x.toFixed(n) : String(x));
  function showDiagnostics(maps, tc) {
    $('nm-warning').hidden = !maps.some((m) => m.disagrees);
    const box = $('normal-maps');
    box.replaceChildren();
    if (!maps.length) {
      const p = document.createElement('p');
      p.className = 'muted small';
      p.textContent = 'no normal maps in the scene';
      box.appendChild(p);
    }
    maps.forEach((m, i) => {
      const card = document.createElement('div');
      card.className = 'nmap' + (m.disagrees ? ' disagrees' : '');
      card.dataset.index = String(i);
      const title = document.createElement('div');
      title.className = 'title';
      title.textContent = m.material;
      card.appendChild(title);
      card.appendChild(kvTable([
        ['read as', m.convention_in_use, 'convention_in_use'],
        ['looks like', m.guess + (m.guess === 'undecided' ? '' : ' (' + fixed(100 * m.confidence, 0) + ' %)'), 'guess'],
        ['channels', m.two_channel ? '2 (Z reconstructed)' : '3', 'two_channel'],
        ['mean length', fixed(m.mean_length, 3), 'mean_length'],
      ]));
      if (m.disagrees) {
        const w = document.createElement('div');
        w.className = 'warning';
        w.dataset.diag = 'warning';
        w.textContent = '⚠ read as ' + m.convention_in_use + ' but looks like ' + m.guess +
          ': the bumps may be inverted.';
        const fix = document.createElement('button');
        fix.type = 'button';
        fix.textContent = 'Try ' + m.guess;
        fix.style.marginTop = '5px';
        fix.addEventListener('click', () => { setField('normal_map_convention', m.guess); showControls(); });
        w.appendChild(document.createElement('br'));
        w.appendChild(fix);
        card.appendChild(w);
      }
      box.appendChild(card);
    });
    const tbox = $('tangent-check');
    tbox.replaceChildren();
    if (!tc) {
      const p = document.createElement('p');
      p.className = 'muted small';
      p.textContent = 'no file tangents to check against MikkTSpace';
      tbox.appendChild(p);
      return;
    }
    tbox.appendChild(kvTable([
      ['corners', String(tc.corners), 'corners'],
      ['sign flips', String(tc.sign_disagreements), 'sign_disagreements'],
      ['angle vs MikkTSpace', 'median ' + fixed(tc.median_deg, 2) + '°, p99 ' + fixed(tc.p99_deg, 2) +
        '°, max ' + fixed(tc.max_deg, 2) + '°', 'angles'],
    ]));
    if (tc.sign_disagreements > 0) {
      const w = document.createElement('div');
      w.className = 'warning';
      w.textContent = '⚠ ' + tc.sign_disagreements + ' corner(s) with the opposite bitangent sign from MikkTSpace';
      tbox.appendChild(w);
    }
  }

  // ---- start ------------------------------------------------------------------------------------
  async function start() {
    bindControls();
    bindCamera();
    let first = null;
    for (let attempt = 0; !first; attempt++) {
      try {
        const r = await api('GET', '/api/status');
        if (r.ok && r.json && r.json.state) first = r.json;
      } catch (e) {
        showError('cannot reach the relief view server');
      }
      if (!first) await new Promise((res) => setTimeout(res, Math.min(2000, 200 * (attempt + 1))));
    }
    status = first;
    state = pick(first.state, URL_FIELDS);
    const fromURL = parseURL();
    if (fromURL.errors.length) showError('ignored from the URL: ' + fromURL.errors.join(', '));
    Object.assign(state, fromURL.fields);
    ab.A = fromURL.ab.A;
    ab.B = fromURL.ab.B;
    ab.side = fromURL.ab.side;
    if (Object.keys(fromURL.fields).length || first.state.preview) {
      // The URL's view first: no frame is shown before the server has it.
      const r = await api('POST', '/api/state', Object.assign({}, fromURL.fields, { preview: false }));
      if (r.ok && r.json) {
        status = r.json;
      } else {
        showError('the URL\'s view was rejected: ' + (r.json && r.json.error ? r.json.error : 'HTTP ' + r.code));
        const again = await api('GET', '/api/status');
        if (again.ok && again.json) status = again.json;
        state = pick(status.state, URL_FIELDS);
      }
    }
    if (ab.side && !matchesSet(ab[ab.side])) ab.side = null;
    showControls();
    writeURL();
    ready = true;
    document.body.dataset.ready = '1';
    const s = status;
    status = null;
    onStatus(s, false);
    layout();
    poll();
  }
  start();
})();
