// The web viewer's shader (server/daemon/web/viewer.js, FRAGMENT) against the C++ lobe, sample
// by sample. viewer_reference (a C++ program) fits the suite's truths and writes, per fit, the
// viewer model of GET /v1/fits/{id}/model and the C++ K = p <h.n> / (4 g(k1) g(k2)) of each lobe
// (model/lobe.h) at 300 direction pairs. This test evaluates the shader's lobe factor on the
// same textures: the GLSL functions below are mirrored line for line in JS, the textures are
// R32F with NEAREST filtering read by texelFetch (Float32Array values), the interpolation is
// the shader's own mix(). The mirror is held to the shader by text: each mirrored GLSL function
// is extracted from viewer.js and compared with the copy here, so a change to the shader's
// lobe fails this test until its mirror follows.
//
// Tolerance, from the texture resolution: u is linear between 1024 profile samples (2048 for a
// product factor) and g bilinear on the shadowing table's 46 x 48 nodes, where the C++ density
// is exact and the C++ g interpolates its own table. The error of linear interpolation is at
// most h^2 max|f''| / 8 per axis; the second (divided, along g's unevenly spaced theta nodes)
// difference of the texture next to the sample stands for f'', and twice the bound is allowed
// (h^2 |f''| / 4) for each of u, g(k1) and g(k2) and each of g's axes, relative to the value, plus 1e-5 for the float32 storage and arithmetic,
// plus 1e-6 of the fit's largest K as the absolute floor (K spans 8 decades over the pairs).
//
// usage: node viewer_shader_test.js --reference VIEWER_REFERENCE --viewer viewer.js --out DIR
'use strict';
const fs = require('fs');
const path = require('path');
const { execFileSync } = require('child_process');

function argument(name) {
  const i = process.argv.indexOf('--' + name);
  if (i < 0 || i + 1 >= process.argv.length) throw new Error('missing --' + name);
  return process.argv[i + 1];
}

// ---- The shader's text --------------------------------------------------------------------

// The GLSL functions this file mirrors, as viewer.js has them (whitespace-normalised).
const MIRRORED = {
  nodeTheta: `float nodeTheta(int i) {
  float x = 1.0 - float(i) / float(gTheta - 1);
  return HALF_PI * (1.0 - x * x);
}`,
  azimuth: `float azimuth(vec3 k) {
  if (length(k.xy) < 1e-20) return 0.0;
  float phi = atan(k.y, k.x);
  return phi < 0.0 ? phi + TWO_PI : phi;
}`,
  gAt: `float gAt(int lobe, vec3 k) {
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
}`,
  factor: `float factor(int row, float x, vec2 lohi, float period) {
  if (period > 0.0) x = x - period * floor(x / period);
  float f = (x - lohi.x) / (lohi.y - lohi.x) * float(dA - 1);
  if (f < 0.0 || f > float(dA - 1)) return 0.0;
  int j0 = min(int(f), dA - 2);
  return mix(texelFetch(density, ivec2(j0, row), 0).r, texelFetch(density, ivec2(j0 + 1, row), 0).r,
             f - float(j0));
}`,
  densityAt: `float densityAt(int lobe, vec3 h) {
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
}`,
  lobeFactor: `float lobeFactor(int lobe, vec3 k1, vec3 k2, vec3 h) {
  float meanCosine = norms[lobe].x;
  if (!(meanCosine > 0.0)) return 0.0;
  float p = densityAt(lobe, h);
  if (!(p > 0.0)) return 0.0;
  float value = p * meanCosine / (4.0 * gAt(lobe, k1) * gAt(lobe, k2));
  return value > 0.0 && value < 3.0e38 ? value : 0.0;
}`,
};

const normalise = (text) => text.replace(/\s+/g, ' ').trim();

/// The text of GLSL function `name` in `source` (from its signature to its closing brace).
function glslFunction(source, name) {
  const start = source.search(new RegExp('\\n(float|vec3|void) ' + name + '\\('));
  if (start < 0) return null;
  let depth = 0;
  for (let i = source.indexOf('{', start); i < source.length; ++i) {
    if (source[i] === '{') ++depth;
    if (source[i] === '}' && --depth === 0) return source.slice(start + 1, i + 1);
  }
  return null;
}

function checkMirror(viewerSource) {
  const match = viewerSource.match(/const FRAGMENT = `([\s\S]*?)`;/);
  if (!match) throw new Error('viewer.js has no FRAGMENT shader');
  const fragment = match[1];
  const changed = [];
  for (const [name, mirrored] of Object.entries(MIRRORED)) {
    const actual = glslFunction(fragment, name);
    if (actual === null || normalise(actual) !== normalise(mirrored)) changed.push(name);
  }
  // The textures the mirror reads as the shader does: R32F, NEAREST, fetched by texelFetch.
  for (const needle of ['gl.R32F', 'gl.TEXTURE_MIN_FILTER, gl.NEAREST', 'gl.TEXTURE_MAG_FILTER, gl.NEAREST']) {
    if (!viewerSource.includes(needle)) changed.push('texture setup (' + needle + ')');
  }
  return changed;
}

// ---- The shader's lobe in JS --------------------------------------------------------------

const PI = Math.PI, HALF_PI = Math.PI / 2, TWO_PI = 2 * Math.PI;
const f32 = Math.fround;
const mix = (a, b, w) => a * (1 - w) + b * w;
const clamp = (x, lo, hi) => Math.min(Math.max(x, lo), hi);

/// The uniforms and textures of setModel (viewer.js) for one viewer model.
function shaderInputs(model) {
  const lobes = model.lobes;
  const g = lobes[0].shadowing;
  const d = lobes[0].density;
  const product = d.kind === 'product';
  const gTable = new Float32Array(g.theta_nodes * g.phi_nodes * lobes.length);
  lobes.forEach((lobe, i) => gTable.set(lobe.shadowing.values, i * g.theta_nodes * g.phi_nodes));
  const rows = product ? 2 : 1;
  const density = new Float32Array(d.samples * rows * lobes.length);
  lobes.forEach((lobe, i) => {
    if (product) {
      density.set(lobe.density.u.values, 2 * i * d.samples);
      density.set(lobe.density.v.values, (2 * i + 1) * d.samples);
    } else {
      density.set(lobe.density.values, i * d.samples);
    }
  });
  return {
    gTable, gWidth: g.phi_nodes, density, dA: d.samples,
    densityKind: product ? 1 : 0,
    coordKind: product ? ['angles', 'disk', 'slope'].indexOf(d.coordinates) : 0,
    gTheta: g.theta_nodes, gPhi: g.phi_nodes,
    axes: lobes.map((l) => [l.phi0, l.alpha_x, l.alpha_y, l.rho_s].map(f32)),
    ranges: lobes.map((l) => (product ? [l.density.u.lo, l.density.u.hi, l.density.v.lo, l.density.v.hi].map(f32) : [0, 0, 0, 0])),
    periods: lobes.map((l) => (product ? [l.density.u.period, l.density.v.period].map(f32) : [0, 0])),
    norms: lobes.map((l) => [l.mean_cosine, l.shadowing.floor].map(f32)),
    minHz: f32(lobes[0].min_half_vector_z),
  };
}

/// The lobe factor of the shader with the relative error the textures' resolution allows.
function shaderLobe(s, lobe, k1, k2, h) {
  const gFetch = (j, row) => s.gTable[row * s.gWidth + j];
  const dFetch = (j, row) => s.density[row * s.dA + j];
  // 0.25 |second difference| at the interval [j0, j0 + 1] of a row, relative to `value`.
  const slack = (fetch, j0, row, count, value, wrap) => {
    let worst = 0;
    for (const j of [j0, j0 + 1]) {
      const lo = wrap ? (j - 1 + count) % count : Math.max(j - 1, 0);
      const hi = wrap ? (j + 1) % count : Math.min(j + 1, count - 1);
      worst = Math.max(worst, Math.abs(fetch(lo, row) - 2 * fetch(j % count, row) + fetch(hi, row)));
    }
    return value > 0 ? 0.25 * worst / value : 0;
  };
  const nodeTheta = (i) => {
    const x = 1 - i / (s.gTheta - 1);
    return HALF_PI * (1 - x * x);
  };
  const azimuth = (k) => {
    if (Math.hypot(k[0], k[1]) < 1e-20) return 0;
    const phi = Math.atan2(k[1], k[0]);
    return phi < 0 ? phi + TWO_PI : phi;
  };
  // Along theta the nodes are not evenly spaced and the weight is linear in theta: f'' from
  // the divided differences at nodes i0 and i0 + 1, times (t1 - t0)^2 / 4.
  const thetaSlack = (j, i0, value) => {
    const f = (i) => gFetch(j, lobe * s.gTheta + i);
    let worst = 0;
    for (const i of [i0, i0 + 1]) {
      if (i < 1 || i > s.gTheta - 2) continue;
      const ta = nodeTheta(i - 1), tb = nodeTheta(i), tc = nodeTheta(i + 1);
      const second = 2 * ((f(i + 1) - f(i)) / (tc - tb) - (f(i) - f(i - 1)) / (tb - ta)) / (tc - ta);
      worst = Math.max(worst, Math.abs(second));
    }
    const width = nodeTheta(i0 + 1) - nodeTheta(i0);
    return value > 0 ? 0.25 * worst * width * width / value : 0;
  };
  const gAt = (k) => {
    const theta = clamp(Math.atan2(Math.hypot(k[0], k[1]), k[2]), 0, HALF_PI);
    const ti = (1 - Math.sqrt(Math.max(0, 1 - theta / HALF_PI))) * (s.gTheta - 1);
    const i0 = Math.min(Math.trunc(ti), s.gTheta - 2);
    const t0 = nodeTheta(i0), t1 = nodeTheta(i0 + 1);
    const wt = clamp((theta - t0) / (t1 - t0), 0, 1);
    const pj = azimuth(k) / (TWO_PI / s.gPhi);
    const whole = Math.trunc(pj);
    const wp = pj - whole;
    const j0 = whole % s.gPhi;
    const j1 = (j0 + 1) % s.gPhi;
    const row = lobe * s.gTheta + i0;
    const a = mix(gFetch(j0, row), gFetch(j1, row), wp);
    const b = mix(gFetch(j0, row + 1), gFetch(j1, row + 1), wp);
    const value = Math.max(mix(a, b, wt), s.norms[lobe][1]);
    // Along phi within a row; along theta across the rows at j0.
    const err = slack(gFetch, j0, row, s.gPhi, value, true) + slack(gFetch, j0, row + 1, s.gPhi, value, true) +
                thetaSlack(j0, i0, value);
    return { value, err };
  };
  const factor = (row, x, lohi, period) => {
    if (period > 0) x = x - period * Math.floor(x / period);
    const f = (x - lohi[0]) / (lohi[1] - lohi[0]) * (s.dA - 1);
    if (f < 0 || f > s.dA - 1) return { value: 0, err: 0 };
    const j0 = Math.min(Math.trunc(f), s.dA - 2);
    const value = mix(dFetch(j0, row), dFetch(j0 + 1, row), f - j0);
    return { value, err: slack(dFetch, j0, row, s.dA, value, false) };
  };
  const densityAt = () => {
    if (h[2] < s.minHz) return { value: 0, err: 0 };
    const ax = s.axes[lobe];
    if (s.densityKind === 0) {
      const c = Math.cos(ax[0]), sn = Math.sin(ax[0]);
      const x = (h[0] * c + h[1] * sn) / h[2] / ax[1];
      const y = (h[1] * c - h[0] * sn) / h[2] / ax[2];
      const root = Math.sqrt(1 + x * x + y * y);
      const zeta = Math.sqrt(Math.max(0, 1 - 1 / root));
      const fj = zeta * (s.dA - 1);
      const j0 = Math.min(Math.trunc(fj), s.dA - 2);
      const u = mix(dFetch(j0, lobe), dFetch(j0 + 1, lobe), fj - j0);
      const z2 = h[2] * h[2];
      return { value: ax[3] * u / (PI * ax[1] * ax[2] * root * root * root * z2 * z2),
               err: slack(dFetch, j0, lobe, s.dA, u, false) };
    }
    let a, b;
    if (s.coordKind === 0) {
      a = Math.acos(clamp(h[2], -1, 1));
      b = azimuth(h);
    } else {
      const c = Math.cos(ax[0]), sn = Math.sin(ax[0]);
      a = h[0] * c + h[1] * sn;
      b = h[1] * c - h[0] * sn;
      if (s.coordKind === 2) { a /= h[2]; b /= h[2]; }
    }
    const range = s.ranges[lobe], period = s.periods[lobe];
    const fu = factor(2 * lobe, a, [range[0], range[1]], period[0]);
    const fv = factor(2 * lobe + 1, b, [range[2], range[3]], period[1]);
    const p = ax[3] * fu.value * fv.value;
    return { value: s.coordKind === 2 ? p / (h[2] * h[2] * h[2]) : p, err: fu.err + fv.err };
  };
  const meanCosine = s.norms[lobe][0];
  if (!(meanCosine > 0)) return { value: 0, err: 0 };
  const p = densityAt();
  if (!(p.value > 0)) return { value: 0, err: 0 };
  const g1 = gAt(k1), g2 = gAt(k2);
  const value = p.value * meanCosine / (4 * g1.value * g2.value);
  return value > 0 && value < 3.0e38 ? { value, err: p.err + g1.err + g2.err } : { value: 0, err: 0 };
}

// ---- The comparison -----------------------------------------------------------------------

function main() {
  const out = argument('out');
  fs.mkdirSync(out, { recursive: true });
  const failures = [];
  const changed = checkMirror(fs.readFileSync(argument('viewer'), 'utf8'));
  if (changed.length) {
    failures.push('viewer.js changed what this test mirrors (' + changed.join(', ') +
                  '): update the JS mirror and MIRRORED in tests/browser/viewer_shader_test.js');
  }
  const referenceFile = path.join(out, 'viewer_reference.json');
  execFileSync(argument('reference'), [referenceFile], { stdio: 'inherit' });
  const cases = JSON.parse(fs.readFileSync(referenceFile, 'utf8'));
  if (cases.length < 11) failures.push('the reference holds ' + cases.length + ' fits, not 11');
  const report = [];
  for (const c of cases) {
    const s = shaderInputs(c.model);
    const lobes = c.model.lobes.length;
    let largest = 0;
    for (const row of c.pairs) for (let l = 0; l < lobes; ++l) largest = Math.max(largest, row[6 + l]);
    let worstRelative = 0, worstRatio = 0, bad = 0, compared = 0, positive = 0;
    for (const row of c.pairs) {
      const k1 = row.slice(0, 3), k2 = row.slice(3, 6);
      const sum = [k1[0] + k2[0], k1[1] + k2[1], k1[2] + k2[2]];
      const length = Math.hypot(sum[0], sum[1], sum[2]);
      const h = sum.map((x) => x / length);
      for (let l = 0; l < lobes; ++l) {
        const expected = row[6 + l];
        const got = shaderLobe(s, l, k1, k2, h);
        const allowed = (got.err + 1e-5) * Math.abs(expected) + 1e-6 * largest;
        const difference = Math.abs(got.value - expected);
        ++compared;
        if (expected > 1e-6 * largest) ++positive;
        if (expected > 1e-6 * largest) worstRelative = Math.max(worstRelative, difference / expected);
        worstRatio = Math.max(worstRatio, difference / allowed);
        if (!(difference <= allowed)) {
          if (++bad <= 3) {
            failures.push(c.name + ' lobe ' + l + ' at k1 ' + k1.map((x) => x.toFixed(4)) + ', k2 ' +
                          k2.map((x) => x.toFixed(4)) + ': shader K ' + got.value + ', C++ K ' + expected +
                          ' (allowed difference ' + allowed + ')');
          }
        }
      }
    }
    if (positive < 0.3 * compared) failures.push(c.name + ': only ' + positive + ' of ' + compared + ' pairs are on the lobe');
    report.push(c.name.padEnd(18) + ' pairs ' + c.pairs.length + ', lobes ' + lobes + ', on the lobe ' + positive +
                ', largest relative difference there ' + worstRelative.toExponential(2) +
                ', largest difference / allowed ' + worstRatio.toFixed(3) + (bad ? ', ' + bad + ' beyond' : ''));
  }
  fs.writeFileSync(path.join(out, 'report.txt'), report.join('\n') + '\n');
  console.log(report.join('\n'));
  if (failures.length) {
    for (const f of failures) console.error('FAIL ' + f);
    process.exit(1);
  }
  console.log('the shader\'s lobe matches the C++ lobe at every pair of ' + cases.length + ' fits');
}

main();
