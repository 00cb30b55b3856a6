// The MaterialX export checked by MaterialX's own library (its WebAssembly build, npm package
// @needle-tools/materialx, MaterialX 1.39), headless in Node.js: for an anisotropic, an
// isotropic and a metallic fit, `brdfmap export --to materialx` must validate against the
// standard libraries and generate an ESSL shader, and carry the tangent rotation as
// standard_surface reads it (specular_rotation x 360 deg). A spoiled document must fail
// validation, so the check can fail.
//
// Usage: node materialx_test.mjs --cli BRDFMAP --out DIR
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

function parseArgs(argv) {
  const args = {};
  for (let i = 2; i + 1 < argv.length; i += 2) args[argv[i].replace(/^--/, '')] = argv[i + 1];
  if (!args.cli || !args.out) throw new Error('usage: node materialx_test.mjs --cli BRDFMAP --out DIR');
  return args;
}

async function loadMaterialX() {
  const here = path.dirname(fileURLToPath(import.meta.url));
  const bin = path.join(here, 'node_modules', '@needle-tools', 'materialx', 'bin');
  if (!fs.existsSync(bin)) throw new Error('MaterialX is not installed: run `npm ci` in tests/browser');
  // The Emscripten loader reads its files with Node's require and fs.
  globalThis.require = createRequire(import.meta.url);
  globalThis.__dirname = bin;
  const { default: factory } = await import(path.join(bin, 'JsMaterialXGenShader.js'));
  // The package names its preloaded library data .data.txt.
  return factory({ locateFile: (file) => path.join(bin, file.endsWith('.data') ? file + '.txt' : file) });
}

function exportFit(cli, dir, name, synth) {
  const table = path.join(dir, name + '.csv');
  execFileSync(cli, ['synth', ...synth, '--out', table], { stdio: 'ignore' });
  execFileSync(cli, ['fit', table, '--quality', 'draft', '--quiet', '--out', path.join(dir, name)],
               { stdio: 'ignore' });
  const file = path.join(dir, name + '.mtlx');
  execFileSync(cli, ['export', path.join(dir, name, 'fit.json'), '--to', 'materialx', '-o', file],
               { stdio: 'ignore' });
  return fs.readFileSync(file, 'utf8');
}

async function check(mx, xml, label) {
  const doc = mx.createDocument();
  await mx.readFromXmlString(doc, xml);
  const generator = mx.EsslShaderGenerator.create();
  const context = new mx.GenContext(generator);
  doc.setDataLibrary(mx.loadStandardLibraries(context));
  const valid = doc.validate();
  const surface = doc.getChild('brdfmap_surface');
  const result = { valid, nodedef: surface && surface.getNodeDef() ? surface.getNodeDef().getName() : '' };
  if (!valid) return result;
  const element = mx.findRenderableElement(doc);
  assert.ok(element, label + ': no renderable element');
  const shader = generator.generate(element.getNamePath(), element, context);
  result.pixel_shader_chars = shader.getSourceCode('pixel').length;
  result.specular_rotation = Number(surface.getInput('specular_rotation').getValueString());
  return result;
}

const args = parseArgs(process.argv);
fs.rmSync(args.out, { recursive: true, force: true });
fs.mkdirSync(args.out, { recursive: true });
const mx = await loadMaterialX();
const cases = {
  anisotropic: ['--model', 'ggx', '--alpha-x', '0.3', '--alpha-y', '0.1', '--tangent-angle', '30',
                '--rho-d', '0.1,0.2,0.3'],
  isotropic: ['--model', 'ggx', '--alpha-x', '0.2', '--alpha-y', '0.2', '--rho-d', '0.3,0.2,0.1'],
  metal: ['--model', 'ggx', '--alpha-x', '0.2', '--alpha-y', '0.2', '--r0', '0.95,0.64,0.54',
          '--rho-d', '0,0,0'],
};
const results = {};
for (const [name, synth] of Object.entries(cases)) {
  const xml = exportFit(args.cli, args.out, name, synth);
  const r = await check(mx, xml, name);
  results[name] = r;
  assert.ok(r.valid, name + ': MaterialX does not validate the export');
  assert.equal(r.nodedef, 'ND_standard_surface_surfaceshader', name + ': node definition');
  assert.ok(r.pixel_shader_chars > 1000, name + ': no shader generated');
}
// The anisotropic fit's axis is turned by 30 deg: standard_surface reads 30 / 360.
assert.ok(Math.abs(results.anisotropic.specular_rotation - 30 / 360) < 2e-3,
          'specular_rotation ' + results.anisotropic.specular_rotation + ', expected 30 / 360');
// The validator can fail: a float input given a colour is refused.
const spoiled = fs.readFileSync(path.join(args.out, 'isotropic.mtlx'), 'utf8')
  .replace(/name="specular_roughness" type="float"/, 'name="specular_roughness" type="color3"');
assert.equal((await check(mx, spoiled, 'spoiled')).valid, false, 'a spoiled document validated');
console.log(JSON.stringify(results, null, 1));
console.log('materialx test OK');
