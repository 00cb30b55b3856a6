'use strict';
// The web viewer of brdfmapd in a real browser: a brdfmapd with a bearer token on a free
// loopback port and a temporary data directory, headless Chromium driven by puppeteer-core.
// It enters the token, uploads a synthetic table, watches the progress bar reach done, checks
// from screenshots that the spheres are drawn, compares the WebGL frame with the server's PNG
// for the same light, checks the summary (the quality report included) against each job's
// fit.json for five fits (exact, disk, noisy, coated paint, mild noise), fills a holed table's
// measured preview through the "measured holes" choice, fits an RGL .bsdf file picked as a
// table, uploads a bad file and sees its error,
// downloads fit.json, and fails on any console error.
//
// node viewer_test.js --daemon PATH/brdfmapd --cli PATH/brdfmap --out DIR [--chromium PATH]
const assert = require('assert');
const crypto = require('crypto');
const fs = require('fs');
const os = require('os');
const path = require('path');
const { spawn, execFileSync } = require('child_process');

// Passing verdict rows whose highlight clause checkQualityReport compared (at least one must be).
let passingHighlights = 0;
let puppeteer;
try {
  puppeteer = require('puppeteer-core');
} catch (e) {
  console.error('puppeteer-core is not installed: run `npm ci` in tests/browser');
  process.exit(1);
}

// The WebGL frame against the server's PNG on the sphere (pixels inside 0.95 of the radius):
// mean absolute difference over R, G, B in 8-bit levels (1 level = 1/255). The shader reads
// the same g tables and evaluates the density from 1024 profile samples (elliptical form) or
// 2048 samples of each factor (product forms) in single precision; measured in SwiftShader:
// 0 levels for the elliptical fit, 0.0001 (max 1) for a per-channel disk fit. The bound
// leaves room for GPUs that round otherwise, while a wrong frame, tangent, light or exposure
// is tens of levels off over large areas (checked below with a frame at another light).
const MAX_MEAN_DIFFERENCE = 0.5;
const MAX_PIXEL_DIFFERENCE = 8;

function parseArgs(argv) {
  const args = { chromium: '/usr/bin/chromium' };
  for (let i = 2; i < argv.length; i += 2) {
    const key = argv[i].replace(/^--/, '');
    if (!['daemon', 'cli', 'out', 'chromium'].includes(key) || argv[i + 1] === undefined) {
      console.error('usage: node viewer_test.js --daemon BRDFMAPD --cli BRDFMAP --out DIR [--chromium PATH]');
      process.exit(2);
    }
    args[key] = argv[i + 1];
  }
  if (!args.daemon || !args.cli || !args.out) {
    console.error('usage: node viewer_test.js --daemon BRDFMAPD --cli BRDFMAP --out DIR [--chromium PATH]');
    process.exit(2);
  }
  return args;
}

function startDaemon(daemonPath, dataDir, tokenFile) {
  const child = spawn(daemonPath, ['--host', '127.0.0.1', '--port', '0', '--data-dir', dataDir,
                                   '--token-file', tokenFile],
                      { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  child.stderr.on('data', (chunk) => { log += chunk; });
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('brdfmapd did not start:\n' + log)), 20000);
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const match = /listening on (http:\/\/127\.0\.0\.1:\d+)/.exec(out);
      if (match) {
        clearTimeout(timer);
        resolve({ child, url: match[1], log: () => log });
      }
    });
    child.on('exit', (code) => reject(new Error('brdfmapd exited with ' + code + ':\n' + log)));
  });
}

// Statistics of PNG screenshots, decoded by the browser: per image the mean and standard
// deviation of the luminance on the sphere (inside 0.95 of the radius) and of the background
// (outside 1.05), the largest channel value on the sphere; for two images the mean and largest
// absolute difference on the sphere.
async function pixelStats(page, pngs) {
  const encoded = pngs.map((png) => Buffer.from(png).toString('base64'));
  return page.evaluate(async (list) => {
    const images = [];
    for (const b64 of list) {
      const img = new Image();
      img.src = 'data:image/png;base64,' + b64;
      await img.decode();
      const c = document.createElement('canvas');
      c.width = img.naturalWidth;
      c.height = img.naturalHeight;
      const ctx = c.getContext('2d');
      ctx.drawImage(img, 0, 0);
      images.push({ w: c.width, h: c.height, data: ctx.getImageData(0, 0, c.width, c.height).data });
    }
    const region = (w, h, col, row) => {
      const x = (2 * col + 1) / w - 1, y = 1 - (2 * row + 1) / h;
      const r2 = x * x + y * y;
      return r2 <= 0.95 * 0.95 ? 'sphere' : r2 > 1.05 * 1.05 ? 'background' : 'edge';
    };
    const out = images.map(({ w, h, data }) => {
      const acc = { sphere: [0, 0, 0], background: [0, 0, 0] };
      let max = 0;
      for (let row = 0; row < h; ++row) {
        for (let col = 0; col < w; ++col) {
          const where = region(w, h, col, row);
          if (where === 'edge') continue;
          const i = 4 * (row * w + col);
          const lum = 0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2];
          acc[where][0] += 1; acc[where][1] += lum; acc[where][2] += lum * lum;
          if (where === 'sphere') max = Math.max(max, data[i], data[i + 1], data[i + 2]);
        }
      }
      const summary = (a) => {
        const mean = a[1] / Math.max(1, a[0]);
        return { pixels: a[0], mean, sd: Math.sqrt(Math.max(0, a[2] / Math.max(1, a[0]) - mean * mean)) };
      };
      return { width: w, height: h, sphere: summary(acc.sphere), background: summary(acc.background), max };
    });
    let difference = null;
    if (images.length === 2) {
      const [a, b] = images;
      if (a.w === b.w && a.h === b.h) {
        let sum = 0, count = 0, largest = 0;
        for (let row = 0; row < a.h; ++row) {
          for (let col = 0; col < a.w; ++col) {
            if (region(a.w, a.h, col, row) !== 'sphere') continue;
            const i = 4 * (row * a.w + col);
            for (let c = 0; c < 3; ++c) {
              const d = Math.abs(a.data[i + c] - b.data[i + c]);
              sum += d; count += 1; largest = Math.max(largest, d);
            }
          }
        }
        difference = { mean: sum / count, max: largest };
      }
    }
    return { images: out, difference };
  }, encoded);
}

async function waitFor(page, description, predicate, arg, timeoutMs = 60000) {
  try {
    await page.waitForFunction(predicate, { timeout: timeoutMs, polling: 50 }, arg);
  } catch (e) {
    throw new Error('timed out waiting for ' + description);
  }
}

async function setSlider(page, id, value) {
  await page.$eval('#' + id, (el, v) => {
    el.value = String(v);
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, value);
}

// Waits until the live frame and both server previews show `tag` ("THETA,PHI|EV") of fit `id`.
async function waitForLight(page, tag, id) {
  await waitFor(page, 'the spheres of ' + id + ' at ' + tag, ([t, fit]) =>
    ['live', 'fitted-preview', 'measured-preview'].every((e) => {
      const d = document.getElementById(e).dataset;
      return d.light === t && d.fit === fit;
    }), [tag, id]);
}

// The summary table's rows (data-key -> value text) against the job's own fit.json, fetched
// here from the API: the page must show the fit's numbers, not other ones.
async function checkSummary(page, server, name) {
  await waitFor(page, name + ': the fit summary', (id) =>
    document.getElementById('fit-summary').dataset.fit === id && !document.getElementById('fit-summary').hidden &&
    document.querySelectorAll('#summary-table tr').length >= 5, server.id);
  const rows = await page.evaluate(() => Object.fromEntries(
    [...document.querySelectorAll('#summary-table tr')].map((tr) => [tr.dataset.key, tr.querySelector('td').textContent])));
  const res = await fetch(server.url + '/v1/fits/' + server.id, { headers: { Authorization: 'Bearer ' + server.token } });
  assert.strictEqual(res.status, 200, name + ': job resource');
  const doc = (await res.json()).result;
  const q = doc.diagnostics.quality;
  const three = (x) => Number(x.toPrecision(3)).toString();
  assert.ok(rows.rel_rms.startsWith(three(q.rel_rms_cos) + '  (r ' + three(q.channels.r.rel_rms_cos)),
            name + ': relative RMS row ' + JSON.stringify(rows.rel_rms) + ' for ' + q.rel_rms_cos);
  assert.ok(rows.rel_rms.endsWith('over ' + q.samples + ' observed samples'), name + ': ' + rows.rel_rms);
  assert.strictEqual(rows.log_rms, three(q.log_rms), name + ': log RMS row');
  assert.ok(rows.rho_d.startsWith(three(doc.parameters.rho_d[0]) + ', '), name + ': rho_d row ' + rows.rho_d);
  if (doc.diagnostics.status === 'iteration_cap') {
    assert.match(rows.status, /^iteration cap: usable, /, name + ': status row');
  } else {
    assert.strictEqual(rows.status, doc.diagnostics.status, name + ': status row');
  }
  const reasons = await page.$$eval('#summary-reasons dd', (dds) => dds.map((dd) => dd.textContent));
  if (doc.diagnostics.isotropy_reason) {
    assert.ok(reasons.includes(doc.diagnostics.isotropy_reason), name + ': the isotropy reason is not listed');
  }
  const flagged = await page.$eval('#summary-table tr[data-key="verdict"]', (tr) => tr.classList.contains('flagged'));
  checkQualityReport(rows, reasons, flagged, doc, name);
  return { rows, doc };
}

// The quality report's rows (verdict, log-ratio RMS and its worst cell, body, log-ratio stage,
// down-weighted samples) against fit.json's quality, verdict, log_ratio and parameters.body.
function checkQualityReport(rows, reasons, flagged, doc, name) {
  const d = doc.diagnostics;
  const q = d.quality;
  const v = d.verdict;
  const lr = d.log_ratio;
  const three = (x) => Number(x.toPrecision(3)).toString();
  const cell = (w) => 'θi ' + w.theta_i_min_deg + '–' + w.theta_i_max_deg + '°, θo ' + w.theta_o_min_deg + '–' +
                      w.theta_o_max_deg + '°';
  const fails = v.diffuse_lost || v.amplitude_above_one || v.misses_rows;
  if (fails) {
    assert.strictEqual(rows.verdict, v.line, name + ': verdict row');
    assert.ok(v.line.length > 0, name + ': a failed check without its line');
  } else {
    assert.match(rows.verdict, /^passes: /, name + ': verdict row');
    // The highlight's brightness and colour, as the CLI's report words them (cmd_fit.cpp):
    // |exp(median) - 1| and exp(largest - smallest channel median) - 1, in whole percent.
    const h = v.highlight;
    if (h && h.samples > 0) {
      const r = h.channel_median_log_ratio;
      assert.ok(Array.isArray(r) && r.length === 3, name + ': fit.json without the channels\' medians');
      const expected = ', the highlight within ' + (100 * Math.abs(Math.exp(h.median_log_ratio) - 1)).toFixed(0) +
                       ' % and its channels within ' + (100 * (Math.exp(Math.max(...r) - Math.min(...r)) - 1)).toFixed(0) +
                       ' % of each other';
      assert.ok(rows.verdict.endsWith(expected), name + ': verdict row ' + JSON.stringify(rows.verdict) +
                ' does not end with ' + JSON.stringify(expected));
      passingHighlights += 1;
    }
  }
  assert.strictEqual(flagged, fails, name + ': the verdict is prominent exactly when it flags something');
  if (v.amplitude_above_one) {
    assert.match(rows.amplitude, /\(F (exceeds 1|reaches \S+): brighter than a perfect mirror\)$/, name + ': amplitude row');
  }
  const c = q.channels;
  assert.ok(rows.log_ratio_rms.startsWith(three(q.log_ratio_rms) + '  (r ' + three(c.r.log_ratio_rms) + ', g ' +
                                          three(c.g.log_ratio_rms) + ', b ' + three(c.b.log_ratio_rms) + ')'),
            name + ': log-ratio RMS row ' + JSON.stringify(rows.log_ratio_rms));
  const l = q.worst_log_region;
  if (l.samples > 0) {
    assert.ok(rows.log_ratio_rms.endsWith('; worst at ' + cell(l) + ': ' + Math.round(100 * l.share) + ' % of it, ' +
                                          three(l.log_ratio_rms) + ' there'),
              name + ': worst log-ratio cell ' + JSON.stringify(rows.log_ratio_rms));
  }
  const body = doc.parameters.body;
  assert.ok(rows.body.startsWith(body.kind + ': '), name + ': body row ' + rows.body);
  if (body.kind === 'coated' || body.kind === 'shadowed') assert.ok(rows.body.endsWith(', s ' + Number(body.grazing.toPrecision(4))), name + ': ' + rows.body);
  const held = lr.candidate_holdout_log > 0
    ? 'held-out log ratio ' + three(lr.candidate_holdout_log) + " against the previous model's " + three(lr.current_holdout_log)
    : "screened out; the current model's held-out log ratio " + three(lr.current_holdout_log);
  const stage = lr.taken ? 'kept (' + lr.body + ' body): ' + held : lr.ran ? 'not kept: ' + held : 'not run';
  assert.ok(rows.log_ratio_stage.startsWith(stage), name + ': log-ratio stage row ' + JSON.stringify(rows.log_ratio_stage) +
            ' for ' + JSON.stringify(stage));
  if (lr.reason) assert.ok(reasons.includes(lr.reason), name + ': the log-ratio stage reason is not listed');
  const dw = lr.down_weighted;
  if (dw.values > 0) {
    assert.strictEqual(rows.down_weighted, dw.values + ' of ' + dw.compared + ' values (|log ratio| above ' +
                       three(dw.threshold) + '), r/g/b ' + dw.per_channel.r + '/' + dw.per_channel.g + '/' +
                       dw.per_channel.b + '; most (' + dw.in_region + ') at ' + cell(dw), name + ': down-weighted row');
  } else {
    assert.strictEqual(rows.down_weighted, 'none', name + ': down-weighted row');
  }
}

// The live canvas (a screenshot of it) against the server's PNG for the same light, fetched
// here directly from the API (not the page's copy of it).
async function compareLiveWithServer(page, out, name, server) {
  const [tag, liveFit] = await page.$eval('#live', (c) => [c.dataset.light, c.dataset.fit]);
  assert.strictEqual(liveFit, server.id, name + ': the live view shows another fit');
  const [lightText, exposure] = tag.split('|');
  const res = await fetch(server.url + '/v1/fits/' + server.id + '/preview.png?light=' + lightText +
                          '&exposure=' + exposure + '&size=256',
                          { headers: { Authorization: 'Bearer ' + server.token } });
  assert.strictEqual(res.status, 200, 'server preview for ' + tag);
  const png = Buffer.from(await res.arrayBuffer());
  const live = await (await page.$('#live')).screenshot({ type: 'png' });
  fs.writeFileSync(path.join(out, name + '-webgl.png'), live);
  fs.writeFileSync(path.join(out, name + '-server.png'), png);
  const stats = await pixelStats(page, [live, png]);
  assert.ok(stats.difference, name + ': the images differ in size: ' + JSON.stringify(stats.images));
  return stats;
}

function checkSphere(label, s) {
  // Drawn: the sphere is well above the background (the page shows level 40 there) and not
  // one flat colour.
  assert.ok(s.sphere.pixels > 40000, label + ': sphere region too small: ' + JSON.stringify(s));
  assert.ok(s.sphere.mean > s.background.mean + 20,
            label + ': the sphere is not brighter than the background: ' + JSON.stringify(s));
  assert.ok(s.sphere.sd > 3, label + ': the sphere is flat (blank?): ' + JSON.stringify(s));
  assert.ok(s.max > 150, label + ': no highlight on the sphere: ' + JSON.stringify(s));
}

// A clear coat (index 1.5, GGX α 0.08) over a Lambertian base of albedo (0.3, 0.15, 0.05), as
// core/synth/coated_paint.h defines it (exact unpolarised Fresnel reflectance F; the body weighted
// by the transmission 1 − F at both ends, normalised at normal incidence), on a goniometer layout:
// θi 0, 20, 40, 60° at φi 180°, θo 0–87° by 3°, φo by 30°. Outside the model's family: its body
// falls off towards grazing as the coated body does, which a Lambert body cannot follow.
function coatedPaintCsv() {
  const eta = 1.5, alpha = 0.08, rhoD = [0.3, 0.15, 0.05];
  const fresnel = (c) => {
    c = Math.min(1, Math.max(0, c));
    const g = Math.sqrt(eta * eta - 1 + c * c);
    const a = (g - c) / (g + c), b = (c * (g + c) - 1) / (c * (g - c) + 1);
    return 0.5 * a * a * (1 + b * b);
  };
  const dir = (theta, phi) => {
    const t = theta * Math.PI / 180, p = phi * Math.PI / 180;
    return [Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t)];
  };
  const smithG1 = (k) => 2 / (1 + Math.sqrt(1 + alpha * alpha * (1 - k[2] * k[2]) / (k[2] * k[2])));
  const normalTransmission = (1 - fresnel(1)) ** 2;
  const lines = ['theta_i,phi_i,theta_o,phi_o,r,g,b'];
  for (const thetaI of [0, 20, 40, 60]) {
    for (let thetaO = 0; thetaO < 90; thetaO += 3) {
      for (let phiO = 0; phiO < 360; phiO += 30) {
        if (thetaO === 0 && phiO > 0) continue;
        const k1 = dir(thetaI, 180), k2 = dir(thetaO, phiO);
        const sum = k1.map((x, i) => x + k2[i]);
        const norm = Math.hypot(...sum);
        const h = sum.map((x) => x / norm);
        const d = alpha * alpha / (Math.PI * (h[2] * h[2] * (alpha * alpha - 1) + 1) ** 2);
        const specular = fresnel(k1[0] * h[0] + k1[1] * h[1] + k1[2] * h[2]) * d * smithG1(k1) * smithG1(k2) /
                         (4 * k1[2] * k2[2]);
        const body = (1 - fresnel(k1[2])) * (1 - fresnel(k2[2])) / normalTransmission / Math.PI;
        lines.push([thetaI, 180, thetaO, phiO, ...rhoD.map((r) => (specular + r * body).toPrecision(7))].join(','));
      }
    }
  }
  return lines.join('\n') + '\n';
}

// Uploads `file` through the API, selects it in the page, waits for it to succeed and checks its
// summary against its fit.json.
async function uploadAndCheck(page, daemon, token, file, name) {
  const res = await fetch(daemon.url + '/v1/fits?quality=draft&name=' + path.basename(file),
                          { method: 'POST', body: fs.readFileSync(file),
                            headers: { Authorization: 'Bearer ' + token, 'Content-Type': 'text/csv' } });
  assert.strictEqual(res.status, 202, name + ': upload');
  const id = (await res.json()).id;
  await waitFor(page, name + ' in the list', (i) => !!document.querySelector('#fit-list tr[data-id="' + i + '"]'), id);
  await page.click('#fit-list tr[data-id="' + id + '"]');
  await waitFor(page, name + ' to succeed', () =>
    document.getElementById('progress-box').dataset.state === 'succeeded', undefined, 120000);
  return checkSummary(page, { url: daemon.url, id, token }, name);
}

async function main() {
  const args = parseArgs(process.argv);
  const out = path.resolve(args.out);
  fs.mkdirSync(out, { recursive: true });
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'brdfmap-browser-'));
  const token = crypto.randomBytes(18).toString('hex');
  const tokenFile = path.join(work, 'token');
  fs.writeFileSync(tokenFile, token + '\n', { mode: 0o600 });
  const table = path.join(work, 'demo.csv');
  execFileSync(args.cli, ['synth', '--grid', '15,75,30', '--out', table], { stdio: 'ignore' });
  // A goniometer-like noisy table (four incidences, 20 % relative and 0.02 1/sr additive noise):
  // the log-ratio stage is kept, the fit misses its own rows by more than the noise floor and
  // the robust loss down-weights many samples.
  const noisy = path.join(work, 'noisy.csv');
  execFileSync(args.cli, ['synth', '--incidence', '0,20,40,60', '--outgoing-step', '3,30', '--noise', '0.2',
                          '--negatives', '0.02', '--rho-d', '0.3,0.15,0.05', '--out', noisy], { stdio: 'ignore' });
  // The same layout with 5 % relative noise only: the log-ratio stage runs and is not kept (its
  // candidate is screened out), and the verdict flags F above 1.
  const mild = path.join(work, 'mild.csv');
  execFileSync(args.cli, ['synth', '--incidence', '0,20,40,60', '--outgoing-step', '3,30', '--noise', '0.05',
                          '--out', mild], { stdio: 'ignore' });
  // A grid with dropouts: the measured preview has holes, which "measured holes" fills.
  const holed = path.join(work, 'holed.csv');
  execFileSync(args.cli, ['synth', '--grid', '15,75,30', '--dropout', '0.15', '--seed', '4', '--out', holed],
               { stdio: 'ignore' });
  // An RGL .bsdf tensor file: an isotropic GGX table fitted and exported by the CLI.
  const isoTable = path.join(work, 'iso.csv');
  const bsdf = path.join(work, 'iso.bsdf');
  execFileSync(args.cli, ['synth', '--alpha-x', '0.2', '--alpha-y', '0.2', '--grid', '15,75,30', '--out', isoTable],
               { stdio: 'ignore' });
  execFileSync(args.cli, ['fit', isoTable, '--quality', 'draft', '--quiet', '-o', path.join(work, 'iso-fit')],
               { stdio: 'ignore' });
  execFileSync(args.cli, ['export', path.join(work, 'iso-fit', 'fit.json'), '--to', 'rgl', '-o', bsdf],
               { stdio: 'ignore' });
  const coated = path.join(work, 'coated.csv');
  fs.writeFileSync(coated, coatedPaintCsv());
  const bad = path.join(work, 'bad.csv');
  fs.writeFileSync(bad, 'theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,95,0,1,1,1\n');

  const daemon = await startDaemon(args.daemon, path.join(work, 'var'), tokenFile);
  let browser;
  const problems = [];
  const requestUrls = [];
  const results = {};
  try {
    // Plain HTTP: the page needs no token, the API does.
    const pageRes = await fetch(daemon.url + '/');
    assert.strictEqual(pageRes.status, 200, 'GET / without a token');
    assert.match(pageRes.headers.get('content-type'), /^text\/html/);
    assert.match(pageRes.headers.get('content-security-policy'), /default-src 'none'/);
    const html = await pageRes.text();
    assert.ok(!/(src|href)="(https?:)?\/\//.test(html), 'the page refers to another site');
    results.page_bytes = Buffer.byteLength(html);
    const listRes = await fetch(daemon.url + '/v1/fits');
    assert.strictEqual(listRes.status, 401, 'GET /v1/fits without a token');

    browser = await puppeteer.launch({
      executablePath: args.chromium,
      headless: true,
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
             '--ignore-gpu-blocklist', '--disable-dev-shm-usage'],
      defaultViewport: { width: 1280, height: 1180, deviceScaleFactor: 1 },
    });
    const page = await browser.newPage();
    // Chromium logs every 4xx answer as a console error. Two are expected, once each: the
    // first list request before the token is entered (401) and the bad upload (400). While the
    // RGL file is shown, its measured previews answer 409 (its samples lie on no regular grid).
    const expectedFailures = [{ status: 401, url: /\/v1\/fits\?limit=/ },
                              { status: 400, url: /\/v1\/fits\?name=bad\.csv&/ }];
    let scatteredPhase = false;
    page.on('console', (message) => {
      if (message.type() !== 'error' && message.type() !== 'assert') return;
      const failed = /^Failed to load resource: the server responded with a status of (\d+)/.exec(message.text());
      const url = (message.location() || {}).url || '';
      if (failed) {
        const i = expectedFailures.findIndex((f) => f.status === +failed[1] && f.url.test(url));
        if (i >= 0) { expectedFailures.splice(i, 1); return; }
        if (+failed[1] === 409 && scatteredPhase && /\/preview\.png\?source=measured&/.test(url)) return;
      }
      problems.push('console: ' + message.text() + (url ? ' (' + url + ')' : ''));
    });
    page.on('pageerror', (error) => problems.push('page error: ' + error.message));
    page.on('request', (request) => requestUrls.push(request.url()));
    const downloads = path.join(out, 'downloads');
    fs.rmSync(downloads, { recursive: true, force: true });
    fs.mkdirSync(downloads, { recursive: true });
    const cdp = await page.createCDPSession();
    await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });

    await page.goto(daemon.url + '/', { waitUntil: 'load' });
    assert.ok(await page.evaluate(() => !!document.createElement('canvas').getContext('webgl2')),
              'this Chromium has no WebGL 2');
    // The token: asked for, entered once, kept in sessionStorage.
    await waitFor(page, 'the token form', () => !document.getElementById('token-form').hidden);
    await page.type('#token-input', token);
    await page.click('#token-form button[type=submit]');
    await waitFor(page, 'the token to be accepted', () => !document.getElementById('token-state').hidden);
    assert.strictEqual(await page.evaluate(() => sessionStorage.getItem('brdfmap.token')), token);

    // Upload by the file picker and watch the progress bar.
    // The high preset keeps this small table's fit running for about a second, so the bar is
    // seen while it moves.
    await page.select('#quality', 'high');
    await (await page.$('#file-input')).uploadFile(table);
    const seen = [];
    const started = Date.now();
    for (;;) {
      const snapshot = await page.evaluate(() => ({
        state: document.getElementById('progress-box').dataset.state,
        value: document.getElementById('progress').position >= 0 ? document.getElementById('progress').value : -1,
        text: document.getElementById('progress-text').textContent,
      }));
      const last = seen[seen.length - 1];
      if (!last || last.state !== snapshot.state || last.text !== snapshot.text) seen.push(snapshot);
      if (['succeeded', 'failed', 'cancelled'].includes(snapshot.state)) break;
      assert.ok(Date.now() - started < 180000, 'the fit did not finish: ' + JSON.stringify(seen));
      await new Promise((r) => setTimeout(r, 40));
    }
    const done = seen[seen.length - 1];
    results.progress_states = seen.map((s) => s.state + ' ' + s.text);
    assert.strictEqual(done.state, 'succeeded', 'fit: ' + JSON.stringify(seen));
    assert.strictEqual(done.value, 1, 'the bar is not full when done');
    assert.match(done.text, /^succeeded in \d/);
    const moving = seen.filter((x) => x.state === 'queued' || x.state === 'running');
    assert.ok(moving.length >= 1, 'the bar was never seen before done: ' + JSON.stringify(seen));
    // The bar shows the job's fraction as reported (a second fitting pass, e.g. the other
    // profile under profile=auto, starts again from 0).
    for (const s of seen.filter((x) => x.state === 'running')) {
      assert.match(s.text, /^\w[\w ]* · outer \d+ · iteration \d+ · \d+%$/, 'running text');
      assert.ok(s.value >= 0 && s.value <= 1, 'the bar is out of range: ' + JSON.stringify(seen));
    }
    await waitFor(page, 'the fit in the list', () =>
      [...document.querySelectorAll('#fit-list tbody tr')].some((tr) => /demo\.csv/.test(tr.textContent) && /succeeded/.test(tr.textContent)));

    const fitId = await page.evaluate(() => document.querySelector('#fit-list tr.selected').dataset.id);
    // The summary: an exact GGX table is fitted as GGX, with no noise to estimate.
    const summary = await checkSummary(page, { url: daemon.url, id: fitId, token }, 'first fit');
    results.summary = summary.rows;
    assert.match(summary.rows.lobe, /^GGX with Smith masking, α \S+ × \S+, axes at /, 'lobe row');
    assert.strictEqual(summary.rows.noise, 'not estimated', 'noise row of an exact table');
    // An exact table: the log-ratio stage is not run (the current model is at rounding), the
    // verdict passes, nothing is down-weighted.
    assert.strictEqual(summary.rows.log_ratio_stage, 'not run', 'log-ratio stage row of an exact table');
    assert.match(summary.rows.verdict, /^passes: /, 'verdict row of an exact table');
    assert.match(summary.rows.verdict, /, the highlight within \d+ % and its channels within \d+ % of each other$/,
                 'verdict row of an exact table: the highlight\'s brightness and colour');
    assert.strictEqual(summary.rows.down_weighted, 'none', 'down-weighted row of an exact table');
    // Both spheres and the live view at the default light, and the plots.
    await waitForLight(page, '30,0|0', fitId);
    await waitFor(page, 'the plots', () => ['distribution-plot', 'slices-plot'].every((id) => {
      const img = document.getElementById(id);
      return img.complete && img.naturalWidth > 0;
    }));
    await page.screenshot({ path: path.join(out, 'viewer.png'), fullPage: true });
    const shots = {};
    for (const id of ['measured-preview', 'fitted-preview', 'live']) {
      shots[id] = await (await page.$('#' + id)).screenshot({ type: 'png' });
      fs.writeFileSync(path.join(out, id + '.png'), shots[id]);
    }
    const sphereStats = await pixelStats(page, Object.values(shots));
    Object.keys(shots).forEach((id, i) => {
      results[id] = sphereStats.images[i];
      checkSphere(id, sphereStats.images[i]);
    });
    for (const id of ['distribution-plot', 'slices-plot']) {
      const plot = await (await page.$('#' + id)).screenshot({ type: 'png' });
      const s = (await pixelStats(page, [plot])).images[0];
      assert.ok(s.width >= 300 && s.sphere.sd > 5, id + ' looks empty: ' + JSON.stringify(s));
    }

    // The WebGL frame against the server's PNG for the same light and exposure.
    const server = { url: daemon.url, id: fitId, token };
    const head = await compareLiveWithServer(page, out, 'light-30-0', server);
    results.difference_30_0 = head.difference;
    await setSlider(page, 'light-theta', 55);
    await setSlider(page, 'light-phi', 120);
    await setSlider(page, 'exposure', 1);
    await waitForLight(page, '55,120|1', fitId);
    const oblique = await compareLiveWithServer(page, out, 'light-55-120-ev1', server);
    results.difference_55_120_ev1 = oblique.difference;
    for (const [name, s] of [['30,0', head], ['55,120 +1 EV', oblique]]) {
      checkSphere('live ' + name, s.images[0]);
      assert.ok(s.difference.mean < MAX_MEAN_DIFFERENCE,
                `light ${name}: WebGL vs server mean |difference| ${s.difference.mean.toFixed(3)} levels >= ${MAX_MEAN_DIFFERENCE}`);
      assert.ok(s.difference.max <= MAX_PIXEL_DIFFERENCE,
                `light ${name}: WebGL vs server largest |difference| ${s.difference.max} levels > ${MAX_PIXEL_DIFFERENCE}`);
    }
    // A frame that is wrong must fail the comparison: the live view at another light.
    await setSlider(page, 'light-phi', 300);
    await waitFor(page, 'the live view at phi 300', () => document.getElementById('live').dataset.light === '55,300|1');
    const wrong = await pixelStats(page, [await (await page.$('#live')).screenshot({ type: 'png' }),
                                          fs.readFileSync(path.join(out, 'light-55-120-ev1-server.png'))]);
    results.difference_wrong_light = wrong.difference;
    assert.ok(wrong.difference.mean > 4 * MAX_MEAN_DIFFERENCE,
              'the comparison cannot tell lights apart: ' + JSON.stringify(wrong.difference));

    // Dragging on the live sphere moves the light (the sliders follow) and redraws.
    const box = await (await page.$('#live')).boundingBox();
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.mouse.down();
    const frames = [];
    for (let i = 1; i <= 10; ++i) {
      await page.mouse.move(box.x + box.width * (0.5 + 0.03 * i), box.y + box.height * (0.5 - 0.02 * i));
      frames.push(await page.$eval('#live', (c) => c.dataset.light));
    }
    await page.mouse.up();
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const dragged = await page.evaluate(() => ({
      theta: +document.getElementById('light-theta').value,
      phi: +document.getElementById('light-phi').value,
      live: document.getElementById('live').dataset.light,
    }));
    results.drag = dragged;
    assert.ok(dragged.theta > 20 && dragged.theta < 50 && dragged.phi > 20 && dragged.phi < 50,
              'drag did not move the light: ' + JSON.stringify(dragged));
    // The live frame shows the dragged light (the sliders hold it to their 0.5 degree step).
    const [liveTheta, livePhi] = dragged.live.split('|')[0].split(',').map(Number);
    assert.ok(Math.abs(liveTheta - dragged.theta) <= 0.5 && Math.abs(livePhi - dragged.phi) <= 0.5,
              'the live view did not follow the drag: ' + JSON.stringify(dragged));
    assert.ok(new Set(frames).size >= 5, 'the live view did not redraw while dragging: ' + JSON.stringify(frames));
    results.redraw_ms = await page.evaluate(() => window.brdfmapViewer.timeRedraws(40));

    // Downloads through the page (the token goes in the header, not the URL).
    await page.click('#downloads a[data-path="fit.json"]');
    await page.click('#downloads a[data-path="table?format=csv"]');
    const deadline = Date.now() + 20000;
    let files = [];
    while (Date.now() < deadline) {
      files = fs.readdirSync(downloads).filter((f) => !f.endsWith('.crdownload'));
      if (files.length >= 2) break;
      await new Promise((r) => setTimeout(r, 100));
    }
    const fitJson = files.find((f) => f.endsWith('-fit.json'));
    const tableCsv = files.find((f) => f.endsWith('-table.csv'));
    assert.ok(fitJson && tableCsv, 'downloads: ' + JSON.stringify(files));
    assert.strictEqual(JSON.parse(fs.readFileSync(path.join(downloads, fitJson), 'utf8')).schema, 'brdfmap.fit/1');
    const csvHead = fs.readFileSync(path.join(downloads, tableCsv), 'utf8').slice(0, 400);
    assert.ok(/^theta_i,phi_i,theta_o,phi_o,r,g,b$/m.test(csvHead), 'table.csv: ' + csvHead);
    // The fitted model itself for BRDF Explorer and as an RGL tensor file.
    await page.click('#downloads a[data-path="export?to=brdf-explorer"]');
    await page.click('#downloads a[data-path="export?to=rgl"]');
    // An anisotropic RGL file is 81 MB and takes the writer seconds of CPU time (docs/exports.md)
    // on the render slots' lowered priority: the deadline leaves room for a loaded machine.
    const exportDeadline = Date.now() + 120000;
    let shaderFile, rglFile;
    while (Date.now() < exportDeadline) {
      files = fs.readdirSync(downloads).filter((f) => !f.endsWith('.crdownload'));
      shaderFile = files.find((f) => f.endsWith('brdfmap.brdf'));
      rglFile = files.find((f) => f.endsWith('brdfmap.bsdf'));
      if (shaderFile && rglFile) break;
      await new Promise((r) => setTimeout(r, 100));
    }
    assert.ok(shaderFile && rglFile, 'export downloads: ' + JSON.stringify(files));
    assert.ok(fs.readFileSync(path.join(downloads, shaderFile), 'utf8').startsWith('analytic\n'),
              'the BRDF Explorer download is not an analytic .brdf file');
    assert.ok(fs.readFileSync(path.join(downloads, rglFile)).subarray(0, 12).equals(Buffer.from('tensor_file\0', 'latin1')),
              'the RGL download is not a tensor file');

    // Another density form with one lobe per channel, uploaded through the API: the shader's
    // grid path and three lobes. Selected in the list, it is drawn and compared the same way.
    const second = await fetch(daemon.url + '/v1/fits?quality=draft&density=disk&per_channel=true&name=disk.csv',
                               { method: 'POST', body: fs.readFileSync(table),
                                 headers: { Authorization: 'Bearer ' + token, 'Content-Type': 'text/csv' } });
    assert.strictEqual(second.status, 202, 'second upload');
    const secondId = (await second.json()).id;
    await waitFor(page, 'the second fit in the list', (id) =>
      !!document.querySelector('#fit-list tr[data-id="' + id + '"]'), secondId);
    await page.click('#fit-list tr[data-id="' + secondId + '"]');
    await waitFor(page, 'the second fit to succeed', () =>
      document.getElementById('progress-box').dataset.state === 'succeeded', undefined, 120000);
    await setSlider(page, 'light-theta', 40);
    await setSlider(page, 'light-phi', 200);
    await waitForLight(page, '40,200|1', secondId);
    // Its summary is the second fit's: a disk mixture, one lobe per channel.
    const secondSummary = await checkSummary(page, { url: daemon.url, id: secondId, token }, 'second fit');
    assert.match(secondSummary.rows.lobe, /^disk mixture density.*one lobe per channel/, 'second lobe row');
    const disk = await compareLiveWithServer(page, out, 'disk-light-40-200-ev1', { url: daemon.url, id: secondId, token });
    results.difference_disk_per_channel_40_200_ev1 = disk.difference;
    checkSphere('live disk', disk.images[0]);
    assert.ok(disk.difference.mean < MAX_MEAN_DIFFERENCE,
              `disk form: WebGL vs server mean |difference| ${disk.difference.mean.toFixed(3)} levels >= ${MAX_MEAN_DIFFERENCE}`);
    assert.ok(disk.difference.max <= MAX_PIXEL_DIFFERENCE,
              `disk form: WebGL vs server largest |difference| ${disk.difference.max} levels > ${MAX_PIXEL_DIFFERENCE}`);

    // A noisy goniometer-like table: the log-ratio stage kept, the verdict flagged, samples
    // down-weighted, each as the job's fit.json has it.
    const noisySummary = await uploadAndCheck(page, daemon, token, noisy, 'noisy fit');
    results.noisy_summary = noisySummary.rows;
    const noisyDiag = noisySummary.doc.diagnostics;
    assert.ok(noisyDiag.log_ratio.taken, 'noisy fit: the log-ratio stage was not kept: ' + noisyDiag.log_ratio.reason);
    assert.match(noisySummary.rows.log_ratio_stage, /^kept \((lambert|coated|shadowed) body\): held-out log ratio /);
    assert.ok(noisyDiag.verdict.misses_rows, 'noisy fit: the verdict does not say it misses its rows');
    assert.match(noisySummary.rows.verdict, /misses its own rows/, 'noisy fit: verdict row');
    assert.ok(noisyDiag.log_ratio.down_weighted.values > 0, 'noisy fit: nothing down-weighted');
    await page.screenshot({ path: path.join(out, 'viewer-noisy.png'), fullPage: true });
    // A coated paint: the stage is kept with the coated body (its held-out error far below the
    // Lambert body's), and the verdict passes.
    const coatedSummary = await uploadAndCheck(page, daemon, token, coated, 'coated paint');
    results.coated_summary = coatedSummary.rows;
    const coatedStage = coatedSummary.doc.diagnostics.log_ratio;
    assert.ok(coatedStage.taken && coatedStage.body === 'coated' && coatedSummary.doc.parameters.body.kind === 'coated',
              'coated paint: the coated body was not kept: ' + coatedStage.reason);
    assert.match(coatedSummary.rows.body, /^coated: .*, s 0\.\d+$/, 'coated paint: body row');
    // Every body's and the profile candidate's error is listed when it was fitted
    // (diagnostics.log_ratio.shadowed_holdout_log, profile_holdout_log).
    assert.ok(coatedStage.shadowed_holdout_log > 0, 'coated paint: the shadowed body was not compared');
    assert.match(coatedSummary.rows.log_ratio_stage,
                 coatedStage.profile_holdout_log > 0
                   ? /^kept \(coated body\): held-out log ratio \S+ against .*; lambert body \S+, coated \S+, shadowed \S+; semi-parametric profile \S+$/
                   : /^kept \(coated body\): held-out log ratio \S+ against .*; lambert body \S+, coated \S+, shadowed \S+$/);
    assert.match(coatedSummary.rows.verdict, /^passes: /, 'coated paint: verdict row');
    await page.screenshot({ path: path.join(out, 'viewer-coated.png'), fullPage: true });
    const mildSummary = await uploadAndCheck(page, daemon, token, mild, 'mild noise');
    results.mild_summary = mildSummary.rows;
    const mildStage = mildSummary.doc.diagnostics.log_ratio;
    assert.ok(mildStage.ran && !mildStage.taken, 'mild noise: the stage was not run or was kept: ' + mildStage.reason);
    assert.match(mildSummary.rows.log_ratio_stage, /^not kept: /, 'mild noise: log-ratio stage row');
    if (mildSummary.doc.diagnostics.verdict.amplitude_above_one) {
      assert.match(mildSummary.rows.verdict, /above a mirror's 1/, 'mild noise: verdict row');
    }

    // A bad file: the problem document's detail appears under the drop zone.
    await (await page.$('#file-input')).uploadFile(bad);
    await waitFor(page, 'the upload error', () => !document.getElementById('upload-error').hidden);
    const errorText = await page.$eval('#upload-error', (el) => el.textContent);
    results.bad_upload_error = errorText;
    assert.match(errorText, /^bad\.csv: line 2, field theta_o: 95 is outside \[0, 90\] degrees$/);
    await page.screenshot({ path: path.join(out, 'viewer-bad-upload.png'), fullPage: true });

    // Dropout holes in a measured preview: strict leaves them (magenta), the viewer's "measured
    // holes" choice reaches the service as measured_interp and fills them.
    await uploadAndCheck(page, daemon, token, holed, 'holed table');
    const holedId = await page.evaluate(() => document.querySelector('#fit-list tr.selected').dataset.id);
    await waitFor(page, 'the holed measured preview', (id) =>
      document.getElementById('measured-preview').dataset.fit === id, holedId);
    const magentaPixels = () => page.evaluate(() => {
      const img = document.getElementById('measured-preview');
      const canvas = document.createElement('canvas');
      canvas.width = img.naturalWidth;
      canvas.height = img.naturalHeight;
      const context = canvas.getContext('2d');
      context.drawImage(img, 0, 0);
      const data = context.getImageData(0, 0, canvas.width, canvas.height).data;
      let count = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (data[i] > 200 && data[i + 1] < 80 && data[i + 2] > 200) ++count;
      }
      return count;
    });
    assert.strictEqual(await page.$eval('#measured-interp', (el) => el.value), 'strict');
    const holesStrict = await magentaPixels();
    fs.writeFileSync(path.join(out, 'measured-holes-strict.png'),
                     await (await page.$('#measured-preview')).screenshot({ type: 'png' }));
    await page.evaluate(() => { delete document.getElementById('measured-preview').dataset.light; });
    await page.select('#measured-interp', 'nearest');
    await waitFor(page, 'the filled measured preview', () => !!document.getElementById('measured-preview').dataset.light);
    const holesNearest = await magentaPixels();
    fs.writeFileSync(path.join(out, 'measured-holes-nearest.png'),
                     await (await page.$('#measured-preview')).screenshot({ type: 'png' }));
    results.measured_hole_pixels = { strict: holesStrict, nearest: holesNearest };
    assert.ok(requestUrls.some((u) => u.includes('/v1/fits/' + holedId + '/preview.png?source=measured&measured_interp=nearest&')),
              'the measured-holes choice did not reach the service');
    // Measured 21110 and 4173 pixels: what stays magenta is the rim beyond the grid's 75 deg,
    // which is not a dropout.
    assert.ok(holesStrict > 1000 && holesNearest < holesStrict / 3,
              'measured holes not filled: ' + JSON.stringify(results.measured_hole_pixels));
    await page.screenshot({ path: path.join(out, 'viewer-holes-filled.png'), fullPage: true });
    // Between incidences: the choice reaches the service and the preview is redrawn.
    assert.strictEqual(await page.$eval('#incidence-interp', (el) => el.value), 'linear');
    await page.evaluate(() => { delete document.getElementById('measured-preview').dataset.light; });
    await page.select('#incidence-interp', 'mirror');
    await waitFor(page, 'the measured preview along the mirror', () => !!document.getElementById('measured-preview').dataset.light);
    assert.ok(requestUrls.some((u) => u.includes('/v1/fits/' + holedId + '/preview.png?source=measured&measured_interp=nearest&incidence_interp=mirror&')),
              'the between-incidences choice did not reach the service');
    await page.select('#incidence-interp', 'linear');
    await page.select('#measured-interp', 'strict');

    // An RGL .bsdf file by the file picker: the service detects it and fits it; the viewer shows
    // the fit and says why there is no measured preview (the file's samples, the nodes of its
    // warped grid, lie on no regular grid).
    await page.select('#quality', 'draft');
    scatteredPhase = true;
    await (await page.$('#file-input')).uploadFile(bsdf);
    await waitFor(page, 'the RGL upload selected', () => {
      const row = document.querySelector('#fit-list tr.selected');
      return !!row && /iso\.bsdf/.test(row.textContent);
    });
    const rglId = await page.evaluate(() => document.querySelector('#fit-list tr.selected').dataset.id);
    await waitFor(page, 'the RGL fit to succeed', (id) =>
      document.getElementById('fit-summary').dataset.fit === id &&
      document.getElementById('progress-box').dataset.state === 'succeeded', rglId, 120000);
    const rglSummary = await checkSummary(page, { url: daemon.url, id: rglId, token }, 'RGL upload');
    results.rgl_summary = rglSummary.rows;
    assert.ok(rglSummary.doc.diagnostics.observed_samples > 3000,
              'RGL upload: ' + rglSummary.doc.diagnostics.observed_samples + ' samples');
    await waitFor(page, 'the RGL fitted preview and the measured note', (id) =>
      document.getElementById('fitted-preview').dataset.fit === id && !document.getElementById('measured-note').hidden, rglId);
    const rglNote = await page.$eval('#measured-note', (el) => el.textContent);
    results.rgl_measured_note = rglNote;
    assert.match(rglNote, /^measured preview: .*regular grid/);
    // And the previous fit's measured sphere is not left on screen above the note.
    assert.strictEqual(await page.$eval('#measured-preview', (el) => getComputedStyle(el).display), 'none',
                       'the previous fit\'s measured preview stays on screen');
    await page.screenshot({ path: path.join(out, 'viewer-rgl.png'), fullPage: true });
    scatteredPhase = false;

    // Without WebGL 2 the page does not ask to drag a sphere it cannot show.
    const plain = await browser.newPage();
    await plain.evaluateOnNewDocument(() => {
      const original = HTMLCanvasElement.prototype.getContext;
      HTMLCanvasElement.prototype.getContext = function (kind, ...rest) {
        return kind === 'webgl2' ? null : original.call(this, kind, ...rest);
      };
    });
    await plain.goto(daemon.url + '/', { waitUntil: 'load' });
    const noWebgl = await plain.evaluate(() => ({
      drag: document.getElementById('drag-note').textContent,
      live: document.getElementById('live-note').hidden ? '' : document.getElementById('live-note').textContent,
    }));
    results.no_webgl = noWebgl;
    assert.ok(!/drag on the live sphere/.test(noWebgl.drag), 'no WebGL: ' + JSON.stringify(noWebgl));
    assert.match(noWebgl.drag, /sliders/);
    assert.match(noWebgl.live, /no WebGL 2/);
    await plain.close();

    // The token never travels in a URL and never reaches the log.
    assert.ok(requestUrls.length > 10, 'too few requests recorded');
    for (const url of requestUrls) assert.ok(!url.includes(token), 'the token is in a URL: ' + url);
    assert.ok(!daemon.log().includes(token), 'the token is in the daemon log');
    assert.ok(/GET \/v1\/fits\/[0-9a-f]+\/model" 200/.test(daemon.log()), 'the model was not fetched');
    assert.deepStrictEqual(problems, [], 'console errors');
    results.screenshots = out;
    assert.ok(passingHighlights > 0, 'no passing verdict with a highlight was compared with the CLI\'s wording');
    console.log(JSON.stringify(results, null, 1));
    console.log('browser test OK');
  } catch (error) {
    if (problems.length) console.error('console errors so far:\n  ' + problems.join('\n  '));
    throw error;
  } finally {
    if (browser) await browser.close();
    daemon.child.kill('SIGTERM');
    await new Promise((r) => daemon.child.once('exit', r));
    fs.rmSync(work, { recursive: true, force: true });
  }
}

main().catch((error) => {
  console.error(error && error.stack ? error.stack : error);
  process.exit(1);
});
