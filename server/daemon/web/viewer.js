'use strict';
// The brdfmapd web viewer: the fits of this service, uploads, progress, server previews and
// plots, downloads, and the fitted model relit live in WebGL (GET /v1/fits/{id}/model).
// Every API call carries the bearer token from sessionStorage in the Authorization header;
// the token never goes into a URL.
(() => {
  const $ = (id) => document.getElementById(id);
  const TOKEN_KEY = 'brdfmap.token';
  const state = {
    fits: [],
    selected: null,     // id of the fit on the right
    job: null,          // its last job resource
    model: null,        // its viewer model document
    pollTimer: 0,
    previewTimer: 0,
    previewSeq: 0,
    needToken: false,
  };

  // ---- API ------------------------------------------------------------------------------
  function token() { return sessionStorage.getItem(TOKEN_KEY) || ''; }

  class ApiError extends Error {
    constructor(status, detail) { super(detail); this.status = status; }
  }

  async function problemDetail(res) {
    const text = await res.text();
    try {
      const doc = JSON.parse(text);
      if (doc && typeof doc.detail === 'string') return doc.detail;
    } catch (e) { /* not a problem document */ }
    return 'HTTP ' + res.status + (text ? ': ' + text.slice(0, 200) : '');
  }

  async function api(path, options = {}) {
    const headers = Object.assign({}, options.headers || {});
    if (token()) headers['Authorization'] = 'Bearer ' + token();
    const res = await fetch(path, Object.assign({}, options, { headers }));
    if (res.status === 401) {
      const detail = await problemDetail(res);
      askForToken(token() ? 'the token was not accepted: ' + detail : detail);
      throw new ApiError(401, detail);
    }
    if (!res.ok) throw new ApiError(res.status, await problemDetail(res));
    return res;
  }
  const apiJson = async (path) => (await api(path)).json();

  // ---- token ----------------------------------------------------------------------------
  function askForToken(message) {
    state.needToken = true;
    $('token-form').hidden = false;
    $('token-state').hidden = true;
    $('token-message').textContent = message || '';
    $('list-message').textContent = 'this service needs its bearer token';
  }
  function tokenAccepted() {
    state.needToken = false;
    $('token-form').hidden = true;
    $('token-state').hidden = !token();
  }
  $('token-form').addEventListener('submit', (event) => {
    event.preventDefault();
    const value = $('token-input').value.trim();
    $('token-input').value = '';
    if (!value) return;
    sessionStorage.setItem(TOKEN_KEY, value);
    $('token-message').textContent = '';
    refreshList();
  });
  $('token-clear').addEventListener('click', () => {
    sessionStorage.removeItem(TOKEN_KEY);
    location.reload();
  });

  // ---- list -----------------------------------------------------------------------------
  async function refreshList() {
    try {
      const doc = await apiJson('/v1/fits?limit=200');
      tokenAccepted();
      state.fits = doc.fits;
      renderList();
    } catch (e) {
      if (e.status !== 401) $('list-message').textContent = 'cannot list fits: ' + e.message;
    }
  }

  function renderList() {
    const body = $('fit-list').tBodies[0];
    body.textContent = '';
    for (const fit of state.fits) {
      const row = body.insertRow();
      row.dataset.id = fit.id;
      if (fit.id === state.selected) row.className = 'selected';
      row.insertCell().textContent = fit.source.name;
      const status = row.insertCell();
      status.textContent = fit.status;
      status.className = 'status-' + fit.status;
      row.insertCell().textContent = (fit.created_at || '').replace('T', ' ').replace(/\.\d+Z$|Z$/, '');
      row.title = fit.id;
      row.addEventListener('click', () => select(fit.id));
    }
    $('list-message').textContent = state.fits.length ? '' : 'no fits yet: upload a table';
  }

  // ---- upload ---------------------------------------------------------------------------
  async function upload(file) {
    const error = $('upload-error');
    error.hidden = true;
    const query = new URLSearchParams({ name: file.name, quality: $('quality').value });
    try {
      const res = await api('/v1/fits?' + query.toString(), {
        method: 'POST',
        headers: { 'Content-Type': 'application/octet-stream' },
        body: file,
      });
      const job = await res.json();
      await refreshList();
      select(job.id);
    } catch (e) {
      // The problem document's detail names the upload (?name=) where the error is in it.
      error.textContent = e.message;
      error.hidden = false;
    }
  }
  $('file-input').addEventListener('change', (event) => {
    const file = event.target.files[0];
    event.target.value = '';
    if (file) upload(file);
  });
  const drop = $('drop-zone');
  drop.addEventListener('dragover', (event) => { event.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (event) => {
    event.preventDefault();
    drop.classList.remove('over');
    const file = event.dataTransfer.files[0];
    if (file) upload(file);
  });

  // ---- one fit --------------------------------------------------------------------------
  function select(id) {
    clearTimeout(state.pollTimer);
    state.selected = id;
    state.job = null;
    state.model = null;
    $('fit-panel').hidden = false;
    $('results').hidden = true;
    $('fit-error').hidden = true;
    $('progress').value = 0;
    $('progress-text').textContent = '';
    $('progress-box').dataset.state = '';
    // Nothing of the previous fit may stay on screen as if it were this one's.
    live.clear();
    for (const img of [$('fitted-preview'), $('measured-preview')]) {
      delete img.dataset.light;
      delete img.dataset.fit;
    }
    for (const row of $('fit-list').tBodies[0].rows) row.classList.toggle('selected', row.dataset.id === id);
    poll(id);
  }

  async function poll(id) {
    if (state.selected !== id) return;
    let job;
    try {
      job = await apiJson('/v1/fits/' + id);
    } catch (e) {
      showFitError(e.message);
      return;
    }
    if (state.selected !== id) return;
    state.job = job;
    $('fit-title').textContent = job.source.name + ' (' + job.source.format + ') — ' + job.id;
    const box = $('progress-box');
    box.dataset.state = job.status;
    const bar = $('progress');
    const text = $('progress-text');
    if (job.status === 'queued') {
      bar.removeAttribute('value');  // indeterminate
      text.textContent = 'queued';
    } else if (job.status === 'running') {
      const p = job.progress || { stage: 'starting', outer_iteration: 0, iteration: 0, fraction: 0 };
      bar.value = p.fraction;
      text.textContent = p.stage + ' · outer ' + p.outer_iteration + ' · iteration ' + p.iteration +
                         ' · ' + Math.round(100 * p.fraction) + '%';
    } else {
      bar.value = job.status === 'succeeded' ? 1 : bar.value || 0;
      text.textContent = job.status + (job.duration_seconds !== undefined
                                       ? ' in ' + job.duration_seconds.toFixed(2) + ' s' : '');
    }
    updateListStatus(job);
    if (job.status === 'queued' || job.status === 'running') {
      state.pollTimer = setTimeout(() => poll(id), 300);
      return;
    }
    if (job.status === 'succeeded') {
      showResults(job);
    } else {
      showFitError(job.error || ('the fit is ' + job.status));
    }
  }

  function updateListStatus(job) {
    const fit = state.fits.find((f) => f.id === job.id);
    if (fit && fit.status !== job.status) { fit.status = job.status; renderList(); }
  }

  function showFitError(message) {
    $('fit-error').textContent = message;
    $('fit-error').hidden = false;
  }

  // ---- the fit's summary: what it reproduces, its model, and why (the fit.json document) -----
  const num = (x, digits = 3) => (typeof x === 'number' && isFinite(x) ? Number(x.toPrecision(digits)).toString() : '—');
  // The passing verdict's highlight clause, as the CLI's fit report words it: the highlight's
  // brightness (its median log ratio) and its colour (the spread of the channels' medians),
  // each in whole percent. Empty without highlight samples.
  function highlightVerdict(h) {
    if (!h || !(h.samples > 0)) return '';
    let clause = ', the highlight within ' + (100 * Math.abs(Math.exp(h.median_log_ratio) - 1)).toFixed(0) + ' %';
    const r = h.channel_median_log_ratio;
    if (Array.isArray(r) && r.length === 3 && r.every((x) => typeof x === 'number' && isFinite(x))) {
      const tint = Math.max(...r) - Math.min(...r);
      clause += ' and its channels within ' + (100 * (Math.exp(tint) - 1)).toFixed(0) + ' % of each other';
    }
    return clause;
  }
  const triple = (v, digits = 3) => (Array.isArray(v) ? v.map((x) => num(x, digits)).join(', ') : '—');

  function lobeText(parameters, isotropic) {
    const lobes = parameters.lobes || [];
    if (!lobes.length) return 'none (diffuse only)';
    const lobe = lobes[0];
    const shared = lobes.length === 1 ? '' : ' (one lobe per channel; the first shown)';
    const angle = isotropic ? '' : ', axes at ' + num(lobe.phi0 * 180 / Math.PI, 4) + '°';
    if (lobe.form === 'elliptical' && lobe.profile === 'student-t') {
      const scale = Math.sqrt(lobe.profile_beta || 1);
      if (lobe.profile_nu === 1) {
        const roughness = isotropic ? 'α ' + num(lobe.alpha_x / scale, 4)
                                    : 'α ' + num(lobe.alpha_x / scale, 4) + ' × ' + num(lobe.alpha_y / scale, 4);
        return 'GGX with Smith masking, ' + roughness + angle + shared;
      }
      return 'Student-t slopes, α ' + num(lobe.alpha_x, 4) + (isotropic ? '' : ' × ' + num(lobe.alpha_y, 4)) +
             ', β ' + num(lobe.profile_beta, 4) + ', ν ' + num(lobe.profile_nu, 4) + angle + shared;
    }
    return lobe.form + ' mixture density' + (lobe.form === 'elliptical' ? ', α ' + num(lobe.alpha_x, 4) +
           (isotropic ? '' : ' × ' + num(lobe.alpha_y, 4)) : '') + angle + shared;
  }

  // A θi × θo cell of the quality report ({theta_i_min_deg, ..., theta_o_max_deg}).
  const cellText = (w) => 'θi ' + w.theta_i_min_deg + '–' + w.theta_i_max_deg + '°, θo ' + w.theta_o_min_deg +
                          '–' + w.theta_o_max_deg + '°';

  function renderSummary(doc, id) {
    $('fit-summary').dataset.fit = id;
    const body = document.querySelector('#summary-table tbody');
    body.textContent = '';
    const reasons = document.querySelector('#summary-reasons dl');
    reasons.textContent = '';
    if (!doc || !doc.diagnostics || !doc.parameters) {
      $('fit-summary').hidden = true;
      return;
    }
    $('fit-summary').hidden = false;
    const d = doc.diagnostics;
    const p = doc.parameters;
    const q = d.quality || {};
    const row = (label, value, key, warn) => {
      const tr = body.insertRow();
      tr.dataset.key = key;
      const th = document.createElement('th');
      th.textContent = label;
      tr.appendChild(th);
      const td = tr.insertCell();
      td.textContent = value;
      if (warn) td.className = 'warn';
    };
    const v = d.verdict;
    if (v && d.status !== 'failed') {
      const flagged = !!(v.diffuse_lost || v.amplitude_above_one || v.misses_rows || v.highlight_missed ||
          v.highlight_tinted);
      // Dark samples alone are no failed check: the fit passes and the line says what the table holds.
      row('verdict', flagged ? v.line : 'passes: ρd above a quarter of the measured floor, F ≤ 1, log ratio ' +
          'on the fit\'s rows within the noise floor' + highlightVerdict(v.highlight) + (v.line ? '; ' + v.line : ''),
          'verdict', flagged);
      if (flagged) body.rows[body.rows.length - 1].classList.add('flagged');
    }
    if (q.assessed) {
      const c = q.channels || {};
      row('relative RMS (cos-weighted)', num(q.rel_rms_cos) + '  (r ' + num((c.r || {}).rel_rms_cos) + ', g ' +
          num((c.g || {}).rel_rms_cos) + ', b ' + num((c.b || {}).rel_rms_cos) + ') over ' + q.samples +
          ' observed samples', 'rel_rms');
      row('log RMS', num(q.log_rms), 'log_rms');
      const l = q.worst_log_region || {};
      row('log-ratio RMS ln((f̂ + 10⁻³) / (f + 10⁻³))', num(q.log_ratio_rms) + '  (r ' + num((c.r || {}).log_ratio_rms) +
          ', g ' + num((c.g || {}).log_ratio_rms) + ', b ' + num((c.b || {}).log_ratio_rms) + ')' +
          (l.samples > 0 ? '; worst at ' + cellText(l) + ': ' + Math.round(100 * l.share) + ' % of it, ' +
                           num(l.log_ratio_rms) + ' there' : ''), 'log_ratio_rms');
      const w = q.worst_region || {};
      if (q.rel_rms_cos < 1e-12) {
        row('largest residual', 'none above rounding: the fit reproduces every sample', 'worst_region');
      } else if (w.samples > 0) {
        row('largest residual', 'θi ' + w.theta_i_min_deg + '–' + w.theta_i_max_deg + '°, θo ' + w.theta_o_min_deg +
            '–' + w.theta_o_max_deg + '°: ' + Math.round(100 * w.share) + ' % of the residual, relative RMS ' +
            num(w.rel_rms_cos) + ' there', 'worst_region');
      }
    }
    const moving = d.status === 'iteration_cap' && q.still_moving;
    row('status', d.status === 'iteration_cap'
      ? 'iteration cap: usable, ' + (moving ? 'still changing by ' + num(q.last_relative_change, 2) : 'no longer moving')
      : d.status, 'status', moving);
    row('specular lobe', lobeText(p, d.isotropic) + (d.isotropic ? ' (isotropic)' : ' (anisotropic)'), 'lobe');
    row('diffuse ρd', triple(p.rho_d) + (v && v.measured_floor ? '  (measured floor ' + triple(v.measured_floor) + ')' : ''),
        'rho_d', v && v.diffuse_lost);
    const b = p.body || { kind: 'lambert' };
    row('body reflection', b.kind === 'coated'
      ? 'coated: ρd / π (1 − s (1 − cos θi)⁵) (1 − s (1 − cos θo)⁵), s ' + num(b.grazing, 4)
      : b.kind === 'shadowed'
        ? 'shadowed: ρd / π (1 − s (1 − cos θi) (1 − cos θo)), s ' + num(b.grazing, 4)
        : 'lambert: ρd / π', 'body');
    const lr = d.log_ratio;
    if (lr) {
      // A candidate screened out on a subset has no full-size held-out error (0): the reason says why.
      const held = (lr.candidate_holdout_log > 0
        ? 'held-out log ratio ' + num(lr.candidate_holdout_log) + ' against the previous model\'s ' + num(lr.current_holdout_log)
        : 'screened out; the current model\'s held-out log ratio ' + num(lr.current_holdout_log)) +
                   (lr.lambert_holdout_log > 0 ? '; lambert body ' + num(lr.lambert_holdout_log) : '') +
                   (lr.coated_holdout_log > 0 ? ', coated ' + num(lr.coated_holdout_log) : '') +
                   (lr.shadowed_holdout_log > 0 ? ', shadowed ' + num(lr.shadowed_holdout_log) : '') +
                   (lr.profile_holdout_log > 0 ? '; semi-parametric profile ' + num(lr.profile_holdout_log) : '');
      row('log-ratio stage', lr.taken ? 'kept (' + lr.body + ' body): ' + held
        : lr.ran ? 'not kept: ' + held : 'not run', 'log_ratio_stage');
      const dw = lr.down_weighted || {};
      row('down-weighted samples', dw.values > 0
        ? dw.values + ' of ' + dw.compared + ' values (|log ratio| above ' + num(dw.threshold) + '), r/g/b ' +
          ((dw.per_channel || {}).r) + '/' + ((dw.per_channel || {}).g) + '/' + ((dw.per_channel || {}).b) +
          '; most (' + dw.in_region + ') at ' + cellText(dw)
        : 'none', 'down_weighted', dw.values > 0);
    }
    row('amplitude F = a + b (1 − k·h)^' + num(p.fresnel_exponent === undefined ? 5 : p.fresnel_exponent),
        'a ' + triple(p.fresnel_r0) + '; b ' + triple(p.fresnel_rise) +
        (d.amplitude_exceeds_bound ? ' (F exceeds 1: brighter than a perfect mirror)'
          : v && v.amplitude_above_one ? ' (F reaches ' + num(v.max_amplitude) + ': brighter than a perfect mirror)' : ''),
        'amplitude', d.amplitude_exceeds_bound || (v && v.amplitude_above_one));
    const n = d.noise || {};
    row('measurement noise', n.estimated
      ? 'σ ' + num(n.additive_sigma, 2) + ' 1/sr + ' + num(100 * n.relative_sigma, 2) + ' % of the value' +
        (n.weighted ? ' (the fit weights each sample by it)' : ' (estimated, not used)')
      : 'not estimated', 'noise');
    for (const [label, text] of [['isotropy', d.isotropy_reason], ['profile', d.profile_reason],
                                 ['tail index', d.tail_reason], ['amplitude', d.amplitude_reason],
                                 ['log-ratio stage', (d.log_ratio || {}).reason],
                                 ...(d.notes || []).map((note) => ['note', note])]) {
      if (!text) continue;
      const dt = document.createElement('dt');
      dt.textContent = label;
      const dd = document.createElement('dd');
      dd.textContent = text;
      reasons.append(dt, dd);
    }
  }

  async function showResults(job) {
    $('results').hidden = false;
    renderSummary(job.result, job.id);
    const id = job.id;
    loadImage($('distribution-plot'), '/v1/fits/' + id + '/plots/distribution.png?size=384');
    loadImage($('slices-plot'), '/v1/fits/' + id + '/plots/slices.png?size=384');
    refreshPreviews();
    try {
      const model = await apiJson('/v1/fits/' + id + '/model');
      if (state.selected !== id) return;
      state.model = model;
      live.setModel(model, id);
      requestDraw();
    } catch (e) {
      $('live-note').textContent = 'live view unavailable: ' + e.message;
      $('live-note').hidden = false;
    }
  }

  // ---- images through the API (the token cannot go into an <img src>) ---------------------
  const objectUrls = new Map();
  async function loadImage(img, path, onError) {
    const seq = (img._seq = (img._seq || 0) + 1);
    try {
      const blob = await (await api(path)).blob();
      if (img._seq !== seq) return false;
      const url = URL.createObjectURL(blob);
      await new Promise((resolve, reject) => {
        img.onload = resolve;
        img.onerror = () => reject(new Error('not an image'));
        img.src = url;
      });
      if (objectUrls.has(img)) URL.revokeObjectURL(objectUrls.get(img));
      objectUrls.set(img, url);
      img.hidden = false;
      return true;
    } catch (e) {
      if (img._seq === seq && onError) onError(e);
      return false;
    }
  }

  function lightText() { return fmt(light.theta) + ',' + fmt(light.phi); }
  function fmt(v) { return String(Math.round(v * 10) / 10); }

  async function refreshPreviews() {
    const id = state.selected;
    if (!id || !state.job || state.job.status !== 'succeeded') return;
    const query = 'light=' + lightText() + '&exposure=' + light.exposure + '&size=256';
    const tag = lightText() + '|' + light.exposure;
    const fitted = $('fitted-preview');
    const measured = $('measured-preview');
    const note = $('measured-note');
    const [fittedOk, measuredOk] = await Promise.all([
      loadImage(fitted, '/v1/fits/' + id + '/preview.png?' + query),
      loadImage(measured, '/v1/fits/' + id + '/preview.png?source=measured&measured_interp=' +
                encodeURIComponent($('measured-interp').value) + '&incidence_interp=' +
                encodeURIComponent($('incidence-interp').value) + '&' + query, (e) => {
        measured.hidden = true;
        note.textContent = 'measured preview: ' + e.message;
        note.hidden = false;
      }),
    ]);
    if (state.selected !== id) return;
    if (fittedOk) { fitted.dataset.light = tag; fitted.dataset.fit = id; }
    if (measuredOk) { measured.dataset.light = tag; measured.dataset.fit = id; note.hidden = true; }
  }

  // ---- downloads ------------------------------------------------------------------------
  for (const link of document.querySelectorAll('#downloads a')) {
    link.addEventListener('click', async (event) => {
      event.preventDefault();
      const id = state.selected;
      if (!id) return;
      const error = $('download-error');
      error.hidden = true;
      try {
        let blob;
        if (link.dataset.path === 'fit.json') {
          const job = await apiJson('/v1/fits/' + id);
          blob = new Blob([JSON.stringify(job.result, null, 2) + '\n'], { type: 'application/json' });
        } else {
          blob = await (await api('/v1/fits/' + id + '/' + link.dataset.path)).blob();
        }
        const url = URL.createObjectURL(blob);
        const a = document.createElement('a');
        a.href = url;
        a.download = id + '-' + link.dataset.file;
        document.body.appendChild(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(url), 10000);
      } catch (e) {
        error.textContent = link.textContent + ': ' + e.message;
        error.hidden = false;
      }
    });
  }

  // ---- light controls -------------------------------------------------------------------
  const light = { theta: 30, phi: 0, exposure: 0 };
  function setLight(theta, phi, fromSlider) {
    light.theta = Math.round(Math.min(150, Math.max(0, theta)) * 10) / 10;
    light.phi = Math.round((((phi % 360) + 360) % 360) * 10) / 10;
    if (!fromSlider) {
      $('light-theta').value = light.theta;
      $('light-phi').value = light.phi;
    }
    $('light-theta-value').textContent = fmt(light.theta);
    $('light-phi-value').textContent = fmt(light.phi);
    changed();
  }
  function changed() {
    requestDraw();
    clearTimeout(state.previewTimer);
    state.previewTimer = setTimeout(refreshPreviews, 200);
  }
  $('light-theta').addEventListener('input', (e) => setLight(+e.target.value, light.phi, true));
  $('light-phi').addEventListener('input', (e) => setLight(light.theta, +e.target.value, true));
  $('exposure').addEventListener('input', (e) => {
    light.exposure = +e.target.value;
    $('exposure-value').textContent = String(light.exposure);
    changed();
  });
  $('measured-interp').addEventListener('change', () => refreshPreviews());
  $('incidence-interp').addEventListener('change', () => refreshPreviews());
  const canvas = $('live');
  let dragging = false;
  function dragTo(event) {
    const rect = canvas.getBoundingClientRect();
    const x = 2 * (event.clientX - rect.left) / rect.width - 1;
    const y = 1 - 2 * (event.clientY - rect.top) / rect.height;
    const r2 = x * x + y * y;
    if (r2 > 1) return;
    // The light comes from the direction of the sphere's normal under the pointer.
    const z = Math.sqrt(1 - r2);
    setLight(Math.acos(z) * 180 / Math.PI, Math.atan2(y, x) * 180 / Math.PI, false);
  }
  canvas.addEventListener('pointerdown', (e) => { dragging = true; canvas.setPointerCapture(e.pointerId); dragTo(e); });
  canvas.addEventListener('pointermove', (e) => { if (dragging) dragTo(e); });
  canvas.addEventListener('pointerup', () => { dragging = false; });

  // ---- WebGL ----------------------------------------------------------------------------
  const VERTEX = `#version 300 es
in vec2 position;
void main() { gl_Position = vec4(position, 0.0, 1.0); }`;

  // The fitted BRDF of core/model/fitted_brdf.h, per pixel as the server's sphere renderer
  // (core/render/sphere_renderer.cpp, sphere_frame.h) shades it, from the tables of
  // GET /v1/fits/{id}/model (json/viewer_model.h).
  const FRAGMENT = `#version 300 es
precision highp float;
precision highp int;
const float PI = 3.14159265358979;
const float HALF_PI = 1.57079632679490;
const float TWO_PI = 6.28318530717959;
uniform highp sampler2D gTable;    // g(k): width phi nodes, height theta nodes x lobes
uniform highp sampler2D density;   // samples x rows: profile one row per lobe, product u, v per lobe
uniform int lobeCount;
uniform int densityKind;           // 0 elliptical profile, 1 product u(a) v(b)
uniform int coordKind;             // product: 0 angles (theta_h, phi_h), 1 disk, 2 slope
uniform int gTheta, gPhi;
uniform int dA;                    // samples per row of the density texture
uniform vec4 axes[3];              // phi0, alpha_x, alpha_y, rho_s
uniform vec4 ranges[3];            // product: u lo, u hi, v lo, v hi
uniform vec2 periods[3];           // product: u period, v period (0: not wrapped)
uniform vec2 norms[3];             // <h.n>, floor of g
uniform float minHz;
uniform vec3 rhoD, r0, rise;
uniform float riseExponent;        // n of the rise (1 - k1.h)^n: 5 Schlick, 1 linear
uniform float bodyGrazing;         // s of the coated body (1 - s (1 - cos)^5) at both ends; 0 = Lambert
uniform float bodyShadowed;        // s of the shadowed body 1 - s (1 - cos_i) (1 - cos_o); 0 = none
uniform vec3 lightDir, radiance;
uniform float solidAngle, exposureScale, size, tangentAngle;
out vec4 color;

float nodeTheta(int i) {
  float x = 1.0 - float(i) / float(gTheta - 1);
  return HALF_PI * (1.0 - x * x);
}

float azimuth(vec3 k) {
  if (length(k.xy) < 1e-20) return 0.0;
  float phi = atan(k.y, k.x);
  return phi < 0.0 ? phi + TWO_PI : phi;
}

float gAt(int lobe, vec3 k) {
  float theta = clamp(atan(length(k.xy), k.z), 0.0, HALF_PI);
  float ti = (1.0 - sqrt(max(0.0, 1.0 - theta / HALF_PI))) * float(gTheta - 1);
  int i0 = min(int(ti), gTheta - 2);
  float t0 = nodeTheta(i0), t1 = nodeTheta(i0 + 1);
  float wt = clamp((theta - t0) / (t1 - t0), 0.0, 1.0);
  float pj = azimuth(k) / (TWO_PI / float(gPhi));
  int whole = int(pj);
  float wp = pj - float(whole);
  int j0 = whole % gPhi;
  int j1 = (j0 + 1) % gPhi;
  int row = lobe * gTheta + i0;
  float a = mix(texelFetch(gTable, ivec2(j0, row), 0).r, texelFetch(gTable, ivec2(j1, row), 0).r, wp);
  float b = mix(texelFetch(gTable, ivec2(j0, row + 1), 0).r, texelFetch(gTable, ivec2(j1, row + 1), 0).r, wp);
  return max(mix(a, b, wt), norms[lobe].y);
}

// One factor of a product density: this row of the density texture samples [lo, hi].
float factor(int row, float x, vec2 lohi, float period) {
  if (period > 0.0) x = x - period * floor(x / period);
  float f = (x - lohi.x) / (lohi.y - lohi.x) * float(dA - 1);
  if (f < 0.0 || f > float(dA - 1)) return 0.0;
  int j0 = min(int(f), dA - 2);
  return mix(texelFetch(density, ivec2(j0, row), 0).r, texelFetch(density, ivec2(j0 + 1, row), 0).r,
             f - float(j0));
}

float densityAt(int lobe, vec3 h) {
  if (h.z < minHz) return 0.0;
  vec4 ax = axes[lobe];
  if (densityKind == 0) {
    float c = cos(ax.x), s = sin(ax.x);
    float x = (h.x * c + h.y * s) / h.z / ax.y;
    float y = (h.y * c - h.x * s) / h.z / ax.z;
    float root = sqrt(1.0 + x * x + y * y);
    float zeta = sqrt(max(0.0, 1.0 - 1.0 / root));
    float fj = zeta * float(dA - 1);
    int j0 = min(int(fj), dA - 2);
    float u = mix(texelFetch(density, ivec2(j0, lobe), 0).r,
                  texelFetch(density, ivec2(j0 + 1, lobe), 0).r, fj - float(j0));
    float z2 = h.z * h.z;
    return ax.w * u / (PI * ax.y * ax.z * root * root * root * z2 * z2);
  }
  // A product u(a) v(b) over the form's coordinates (json/viewer_model.h).
  float a, b;
  if (coordKind == 0) {
    a = acos(clamp(h.z, -1.0, 1.0));
    b = azimuth(h);
  } else {
    float c = cos(ax.x), s = sin(ax.x);
    a = h.x * c + h.y * s;
    b = h.y * c - h.x * s;
    if (coordKind == 2) { a /= h.z; b /= h.z; }
  }
  vec4 range = ranges[lobe];
  vec2 period = periods[lobe];
  float p = ax.w * factor(2 * lobe, a, range.xy, period.x) * factor(2 * lobe + 1, b, range.zw, period.y);
  return coordKind == 2 ? p / (h.z * h.z * h.z) : p;
}

float lobeFactor(int lobe, vec3 k1, vec3 k2, vec3 h) {
  float meanCosine = norms[lobe].x;
  if (!(meanCosine > 0.0)) return 0.0;
  float p = densityAt(lobe, h);
  if (!(p > 0.0)) return 0.0;
  float value = p * meanCosine / (4.0 * gAt(lobe, k1) * gAt(lobe, k2));
  return value > 0.0 && value < 3.0e38 ? value : 0.0;
}

vec3 brdf(vec3 k1, vec3 k2) {
  if (k1.z <= 0.0 || k2.z <= 0.0) return vec3(0.0);
  vec3 h = normalize(k1 + k2);
  float m = 1.0 - clamp(dot(normalize(k1), h), 0.0, 1.0);
  // The rise (1 - c)^n; pow(0, n) is 0 for the n > 0 a model holds.
  vec3 amplitude = r0 + rise * pow(m, riseExponent);
  vec3 factor = lobeCount == 1 ? vec3(lobeFactor(0, k1, k2, h))
                               : vec3(lobeFactor(0, k1, k2, h), lobeFactor(1, k1, k2, h),
                                      lobeFactor(2, k1, k2, h));
  // The body reflection: Lambert, weighted by a coat's transmission at both ends, or shadowed
  // where both directions are grazing (at most one of the two strengths is not 0).
  float mi = 1.0 - k1.z, mo = 1.0 - k2.z;
  float body = (1.0 - bodyGrazing * mi * mi * mi * mi * mi) * (1.0 - bodyGrazing * mo * mo * mo * mo * mo) *
               (1.0 - bodyShadowed * mi * mo);
  return max(rhoD / PI * body + factor * amplitude, vec3(0.0));
}

vec3 srgb(vec3 v) {
  vec3 lo = 12.92 * v;
  vec3 hi = 1.055 * pow(v, vec3(1.0 / 2.4)) - 0.055;
  return mix(hi, lo, vec3(lessThanEqual(v, vec3(0.0031308))));
}

void main() {
  // Pixel centres as in core/render/sphere_frame.h (gl_FragCoord.y counts from the bottom).
  float x = 2.0 * gl_FragCoord.x / size - 1.0;
  float y = 2.0 * gl_FragCoord.y / size - 1.0;
  float r2 = x * x + y * y;
  if (r2 > 1.0) { color = vec4(vec3(40.0 / 255.0), 1.0); return; }
  vec3 n = vec3(x, y, sqrt(max(0.0, 1.0 - r2)));
  vec3 base = vec3(1.0, 0.0, 0.0) - n * n.x;
  if (length(base) < 1e-6) base = vec3(0.0, 1.0, 0.0) - n * n.y;
  base = normalize(base);
  vec3 t = normalize(base * cos(tangentAngle) + cross(n, base) * sin(tangentAngle));
  vec3 b = cross(n, t);
  vec3 rgb = vec3(0.0);
  vec3 k1 = vec3(dot(lightDir, t), dot(lightDir, b), dot(lightDir, n));
  vec3 k2 = vec3(t.z, b.z, n.z);
  if (n.z > 0.0 && k1.z > 0.0) rgb = brdf(k1, k2) * radiance * solidAngle * k1.z;
  color = vec4(srgb(clamp(rgb * exposureScale, 0.0, 1.0)), 1.0);
}`;

  const live = (() => {
    const gl = canvas.getContext('webgl2', { preserveDrawingBuffer: true, antialias: false });
    const note = $('live-note');
    if (!gl) {
      note.textContent = 'this browser has no WebGL 2: the server previews only';
      note.hidden = false;
      // Without the live sphere there is nothing to drag: the sliders move the light.
      $('drag-note').textContent = 'move the light with the sliders (no live sphere without WebGL 2)';
      return { setModel() {}, clear() {}, draw() { return false; } };
    }
    function compile(type, source) {
      const shader = gl.createShader(type);
      gl.shaderSource(shader, source);
      gl.compileShader(shader);
      if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
        throw new Error('shader: ' + gl.getShaderInfoLog(shader));
      }
      return shader;
    }
    const program = gl.createProgram();
    gl.attachShader(program, compile(gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(program, compile(gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
      throw new Error('shader program: ' + gl.getProgramInfoLog(program));
    }
    gl.useProgram(program);
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    const position = gl.getAttribLocation(program, 'position');
    gl.enableVertexAttribArray(position);
    gl.vertexAttribPointer(position, 2, gl.FLOAT, false, 0, 0);
    const loc = (name) => gl.getUniformLocation(program, name);

    function texture(unit, width, height, values) {
      const tex = gl.createTexture();
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, tex);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, width, height, 0, gl.RED, gl.FLOAT, values);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      return tex;
    }
    let textures = [];
    let ready = false;
    let fitId = '';

    function clear() {
      ready = false;
      delete canvas.dataset.light;
      delete canvas.dataset.fit;
      gl.clearColor(40 / 255, 40 / 255, 40 / 255, 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }

    function setModel(model, id) {
      fitId = id;
      for (const t of textures) gl.deleteTexture(t);
      const lobes = model.lobes;
      const g = lobes[0].shadowing;
      const d = lobes[0].density;
      const gValues = new Float32Array(g.theta_nodes * g.phi_nodes * lobes.length);
      lobes.forEach((lobe, i) => gValues.set(lobe.shadowing.values, i * g.theta_nodes * g.phi_nodes));
      const product = d.kind === 'product';
      const rows = product ? 2 : 1;
      const dValues = new Float32Array(d.samples * rows * lobes.length);
      lobes.forEach((lobe, i) => {
        if (product) {
          dValues.set(lobe.density.u.values, (2 * i) * d.samples);
          dValues.set(lobe.density.v.values, (2 * i + 1) * d.samples);
        } else {
          dValues.set(lobe.density.values, i * d.samples);
        }
      });
      textures = [texture(0, g.phi_nodes, g.theta_nodes * lobes.length, gValues),
                  texture(1, d.samples, rows * lobes.length, dValues)];
      gl.uniform1i(loc('gTable'), 0);
      gl.uniform1i(loc('density'), 1);
      gl.uniform1i(loc('lobeCount'), lobes.length);
      gl.uniform1i(loc('densityKind'), product ? 1 : 0);
      gl.uniform1i(loc('coordKind'), product ? ['angles', 'disk', 'slope'].indexOf(d.coordinates) : 0);
      gl.uniform1i(loc('gTheta'), g.theta_nodes);
      gl.uniform1i(loc('gPhi'), g.phi_nodes);
      gl.uniform1i(loc('dA'), d.samples);
      const axes = new Float32Array(12), norms = new Float32Array(6);
      const ranges = new Float32Array(12), periods = new Float32Array(6);
      lobes.forEach((lobe, i) => {
        axes.set([lobe.phi0, lobe.alpha_x, lobe.alpha_y, lobe.rho_s], 4 * i);
        norms.set([lobe.mean_cosine, lobe.shadowing.floor], 2 * i);
        if (product) {
          const { u, v } = lobe.density;
          ranges.set([u.lo, u.hi, v.lo, v.hi], 4 * i);
          periods.set([u.period, v.period], 2 * i);
        }
      });
      gl.uniform4fv(loc('ranges'), ranges);
      gl.uniform2fv(loc('periods'), periods);
      gl.uniform4fv(loc('axes'), axes);
      gl.uniform2fv(loc('norms'), norms);
      gl.uniform1f(loc('minHz'), lobes[0].min_half_vector_z);
      gl.uniform3fv(loc('rhoD'), model.rho_d);
      gl.uniform3fv(loc('r0'), model.fresnel_r0);
      gl.uniform3fv(loc('rise'), model.fresnel_rise);
      // Models stored before the linear rise have Schlick's exponent.
      gl.uniform1f(loc('riseExponent'), model.fresnel_exponent === undefined ? 5 : model.fresnel_exponent);
      // Models stored before the body reflection have Lambert's (grazing 0).
      gl.uniform1f(loc('bodyGrazing'), model.body && model.body.kind === 'coated' ? model.body.grazing : 0);
      gl.uniform1f(loc('bodyShadowed'), model.body && model.body.kind === 'shadowed' ? model.body.grazing : 0);
      // One pixel drawn now: the driver finishes compiling the program here, so the frame
      // times shown are those of redraws.
      gl.viewport(0, 0, 1, 1);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
      ready = true;
    }

    const pixel = new Uint8Array(4);
    function draw() {
      if (!ready) return false;
      const started = performance.now();
      const theta = light.theta * Math.PI / 180, phi = light.phi * Math.PI / 180;
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.uniform3f(loc('lightDir'), Math.sin(theta) * Math.cos(phi), Math.sin(theta) * Math.sin(phi), Math.cos(theta));
      // The server's default light: radiance pi in each channel, solid angle 1.
      gl.uniform3f(loc('radiance'), Math.PI, Math.PI, Math.PI);
      gl.uniform1f(loc('solidAngle'), 1);
      gl.uniform1f(loc('exposureScale'), Math.pow(2, light.exposure));
      gl.uniform1f(loc('size'), canvas.width);
      gl.uniform1f(loc('tangentAngle'), 0);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
      // Reading one pixel waits for the frame, so the time below is the frame's.
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      const ms = performance.now() - started;
      canvas.dataset.light = lightText() + '|' + light.exposure;
      canvas.dataset.fit = fitId;
      canvas.dataset.frameMs = ms.toFixed(2);
      $('frame-time').textContent = ms.toFixed(1) + ' ms/frame';
      return true;
    }
    return { setModel, clear, draw };
  })();

  let drawPending = false;
  function requestDraw() {
    if (drawPending) return;
    drawPending = true;
    requestAnimationFrame(() => { drawPending = false; live.draw(); });
  }

  // For measurements from the console or a test: the mean time of `frames` redraws (ms).
  window.brdfmapViewer = {
    timeRedraws(frames) {
      let total = 0;
      for (let i = 0; i < frames; ++i) {
        setLight(light.theta, (light.phi + 1) % 360, false);
        const t = performance.now();
        live.draw();
        total += performance.now() - t;
      }
      return total / frames;
    },
  };

  refreshList();
  setInterval(() => { if (!state.needToken) refreshList(); }, 3000);
})();
