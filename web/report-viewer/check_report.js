// Checks a report against `video2mesh eval --json` run on the same files:
//   node check_report.js WORK/report/report.json eval.json [render.json [render_holdout.json]]
// The depth and mesh figures must equal eval's (the same library on the same
// inputs, so to the last digit but for JSON's rounding), model.js must decode
// to model/model.glb, and report.html's F-score must be report.json's. With
// render.json (`eval --model` from the input cameras, WORK/frames + WORK/sparse)
// and render_holdout.json (from WORK/frames/holdout + WORK/sparse/holdout),
// the "rendering" section's figures must equal eval's, per frame and pooled.
'use strict';
const assert = require('assert');
const fs = require('fs');
const path = require('path');

const [reportPath, evalPath, renderPath, renderHoldoutPath] = process.argv.slice(2);
const report = JSON.parse(fs.readFileSync(reportPath, 'utf8'));
const evaluation = JSON.parse(fs.readFileSync(evalPath, 'utf8'));
const readRender = (p) => (p ? JSON.parse(fs.readFileSync(p, 'utf8')).render : null);
const render = readRender(renderPath), renderHoldout = readRender(renderHoldoutPath);
const dir = path.dirname(reportPath);
let checked = 0;

function close(actual, expected, what) {
  assert.ok(typeof actual === 'number' && typeof expected === 'number', what + ': not numbers');
  assert.ok(Math.abs(actual - expected) <= 1e-12 * Math.max(1, Math.abs(expected)),
            `${what}: report ${actual}, eval ${expected}`);
  ++checked;
}

function compareDepthStats(r, e, what) {
  close(r.density, e.density, what + ' density');
  for (const key of ['median', 'mean', 'rms', 'p90']) close(r.relative_error[key], e.relative_error[key], `${what} relative error ${key}`);
  assert.strictEqual(r.within.length, e.within.length);
  r.within.forEach((w, i) => close(w.of_truth, e.within[i].of_truth, `${what} within ${w.tolerance}`));
  assert.strictEqual(r.valid_pixels, e.valid_pixels, what + ' valid pixels');
}

// Depth: eval was given the ground truth of the frames with depth maps only.
const depth = report.evaluation.depth;
assert.strictEqual(depth.frames.length, evaluation.depth.frames.length);
compareDepthStats(depth.summary.all, evaluation.depth.summary.all, 'all frames');
assert.strictEqual(depth.summary.regions.length, evaluation.depth.summary.regions.length);
depth.summary.regions.forEach((r, i) => compareDepthStats(r, evaluation.depth.summary.regions[i], 'region ' + r.name));
for (const key of ['bad', 'bad_tolerant']) assert.strictEqual(depth.summary.label_metrics[key], evaluation.depth.summary.label_metrics[key], 'N_B ' + key);
close(depth.summary.label_metrics.bad_permille, evaluation.depth.summary.label_metrics.bad_permille, 'N_B permille');
for (const frame of depth.frames) {
  const peer = evaluation.depth.frames.find((f) => f.frame === frame.frame);
  assert.ok(peer, 'eval has no frame ' + frame.frame);
  compareDepthStats(frame.all, peer.all, 'frame ' + frame.frame);
  assert.strictEqual(frame.all.n_b.bad, peer.all.n_b.bad, 'frame ' + frame.frame + ' N_B');
  assert.ok(fs.statSync(path.join(dir, frame.error_image)).size > 0);
}

// Mesh.
const mesh = report.evaluation.mesh, peer = evaluation.surface;
close(mesh.scene_diagonal, peer.scene_diagonal, 'scene diagonal');
assert.strictEqual(mesh.scores.length, peer.scores.length);
mesh.scores.forEach((s, i) => {
  for (const key of ['tolerance', 'precision', 'recall', 'f_score']) close(s[key], peer.scores[i][key], `tau ${i} ${key}`);
});
for (const side of ['accuracy', 'completeness'])
  for (const key of ['mean', 'median', 'p90']) close(mesh[side].distances[key], peer[side].distances[key], `${side} ${key}`);
close(report.headline.f_score, peer.scores[peer.scores.length - 1].f_score, 'headline F (0.5 %)');

// The viewer's inputs.
if (report.viewer.script) {
  const script = fs.readFileSync(path.join(dir, 'model.js'), 'utf8');
  const match = /window\.V2M_MODEL_GLB_BASE64 = "([A-Za-z0-9+/=]*)";/.exec(script);
  assert.ok(match, 'model.js sets no V2M_MODEL_GLB_BASE64');
  const glb = fs.readFileSync(path.join(dir, '..', report.model.glb));
  assert.ok(Buffer.from(match[1], 'base64').equals(glb), 'model.js does not decode to ' + report.model.glb);
  assert.ok(fs.statSync(path.join(dir, 'viewer.js')).size > 100000, 'viewer.js is not the three.js bundle');
}
// The rendering section: eval --model's figures, frame by frame (by name) and pooled.
const kRenderFigures = ['coverage', 'textured_coverage', 'psnr_db', 'psnr_all_db', 'ssim'];
function compareRender(r, e, what) {
  for (const key of kRenderFigures) {
    if (e[key] === null) assert.strictEqual(r[key], null, `${what} ${key}: report ${r[key]}, eval null`);
    else close(r[key], e[key], `${what} ${key}`);
  }
  for (const key of ['scene_pixels', 'hit_pixels', 'textured_pixels']) assert.strictEqual(r[key], e[key], `${what} ${key}`);
}
if (render) {
  const rendering = report.rendering;
  assert.ok(rendering, 'report.json has no rendering section');
  const peers = render.frames.concat(renderHoldout ? renderHoldout.frames : []);
  assert.strictEqual(rendering.frames.length, peers.length, 'rendered frames (rendering_every must be 1)');
  for (const frame of rendering.frames) {
    const peer = peers.find((f) => f.name === frame.name);
    assert.ok(peer, 'eval rendered no frame ' + frame.name);
    compareRender(frame, peer, 'rendering ' + frame.name);
    assert.strictEqual(frame.held_out, renderHoldout ? renderHoldout.frames.includes(peer) : false, frame.name + ' held out');
    assert.ok(!path.isAbsolute(frame.comparison) && !frame.comparison.split('/').includes('..'), frame.comparison);
    assert.ok(fs.statSync(path.join(dir, frame.comparison)).size > 0, frame.comparison);
  }
  compareRender(rendering.input_views || rendering.overall, render.overall, 'rendering input views');
  if (renderHoldout) compareRender(rendering.held_out, renderHoldout.overall, 'rendering held out');
  else assert.ok(!rendering.held_out, 'held-out figures without held-out frames');
}

const html = fs.readFileSync(path.join(dir, 'report.html'), 'utf8');
const shown = /id="f-score">([0-9.]+)</.exec(html);
assert.ok(shown, 'report.html has no #f-score');
assert.strictEqual(shown[1], report.headline.f_score.toFixed(4));

// The layout (issue 12): the model right under the headline, then the
// sections; per-frame figures as plots, their tables folded in <details>.
const at = (id) => {
  const i = html.indexOf(`id="${id}"`);
  assert.ok(i >= 0, 'report.html has no #' + id);
  return i;
};
const viewerAt = at(report.viewer.script ? 'viewer' : 'viewer-missing');
assert.ok(at('headline') < viewerAt, 'the viewer is not under the headline');
assert.strictEqual(html.indexOf('<h2', at('headline')), html.indexOf('<h2', viewerAt), 'a section before the viewer');
assert.ok(viewerAt < at('depth-section') && at('depth-section') < at('stages-section'), 'section order');
for (const plot of ['plot-depth-accuracy', 'plot-depth-error', 'plot-stage-time'])
  assert.ok(html.includes(`<svg id="${plot}"`), 'no plot ' + plot);
for (const table of ['depth-metrics', 'stages']) {
  const i = at(table), open = html.lastIndexOf('<details', i), close = html.lastIndexOf('</details>', i);
  assert.ok(open >= 0 && close < open, `#${table} is not folded in a <details>`);
}
const tiles = html.slice(at('depth-grid'), html.indexOf('</div>\n', at('depth-grid'))).split('class="tile').length - 1;
assert.strictEqual(tiles, report.depth_previews.length, 'one depth tile per depth map');
console.log(`check_report: ${checked} figures equal to video2mesh eval's; F-score ${shown[1]}`);
