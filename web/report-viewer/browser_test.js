// report.html in headless Chromium (playwright-core, Debian's /usr/bin/chromium,
// WebGL by SwiftShader):
//   NODE_PATH=BUILD/.../report-viewer/node_modules node browser_test.js report.html [canvas.png [page.png]]
// Fails on a console error, a failed request or any request that is not
// file:, data: or blob: (the report must work offline), a viewer that did
// not reach "ready", a blank canvas (pixel variance of a screenshot of it),
// a picture that did not load, or an F-score element that does not show
// report.json's value (or that exists without ground truth). And on the
// layout: the viewer not in the first screen under the headline, plots that
// are not drawn, per-frame tables that are not folded, a depth tile that
// does not open its pair in the lightbox, or a "rendering" section's figures
// that the headline does not show.
'use strict';
const assert = require('assert');
const fs = require('fs');
const path = require('path');
const { pathToFileURL } = require('url');
const { chromium } = require('playwright-core');

const [htmlPath, screenshotPath, pageShotPath] = process.argv.slice(2);
const report = JSON.parse(fs.readFileSync(path.join(path.dirname(htmlPath), 'report.json'), 'utf8'));

// Luminance mean and standard deviation of a PNG, decoded by the page itself.
async function pixelStats(page, png) {
  return page.evaluate(async (base64) => {
    const image = new Image();
    image.src = 'data:image/png;base64,' + base64;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width;
    canvas.height = image.height;
    const context = canvas.getContext('2d');
    context.drawImage(image, 0, 0);
    const data = context.getImageData(0, 0, image.width, image.height).data;
    let sum = 0, sum2 = 0;
    const n = data.length / 4;
    for (let i = 0; i < data.length; i += 4) {
      const y = 0.299 * data[i] + 0.587 * data[i + 1] + 0.114 * data[i + 2];
      sum += y;
      sum2 += y * y;
    }
    const mean = sum / n;
    return { mean, std: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), width: image.width, height: image.height };
  }, png.toString('base64'));
}

// The viewer right under the headline, in the first screen; the plots drawn
// at a readable size; the per-frame tables folded (closed <details>).
async function checkLayout(page) {
  const box = async (selector) => {
    const element = await page.$(selector);
    assert.ok(element, 'no ' + selector);
    return element.boundingBox();
  };
  const headline = await box('#headline');
  const viewer = await box(report.viewer.script ? '#viewer' : '#viewer-missing');
  assert.ok(viewer.y >= headline.y + headline.height && viewer.y < 500, `the viewer is at y = ${viewer.y}`);
  const firstSection = await page.$eval('h2', (h) => h.getBoundingClientRect().top + window.scrollY);
  assert.ok(viewer.y < firstSection, 'a section above the viewer');
  const plots = await page.$$eval('figure.plot svg', (svgs) => svgs.map((s) => s.getBoundingClientRect().width));
  assert.ok(plots.length >= 3, `${plots.length} plots`);
  for (const width of plots) assert.ok(width > 300, `a plot ${width} px wide`);
  for (const table of ['#depth-metrics', '#stages'])
    if (await page.$(table)) assert.strictEqual(await page.isVisible(table), false, table + ' is not folded');
  return plots.length;
}

// The first tile of `grid` opens its pictures, larger than the thumbnails,
// → steps to the next tile and Esc closes.
async function checkLightbox(page, grid) {
  const tiles = await page.$$(`#${grid} .tile`);
  if (tiles.length === 0) return 0;
  const thumbnails = await tiles[0].$$eval('img', (images) => images.map((i) => i.getBoundingClientRect().width));
  await tiles[0].scrollIntoViewIfNeeded();
  await tiles[0].click();
  await page.waitForSelector('#lightbox:not([hidden])', { timeout: 5000 });
  const large = await page.$$eval('#lightbox .lb-body img', (images) =>
    images.map((i) => ({ width: i.getBoundingClientRect().width, loaded: i.naturalWidth > 0 })));
  assert.strictEqual(large.length, thumbnails.length, grid + ': the lightbox shows another number of pictures');
  large.forEach((l, i) => {
    assert.ok(l.loaded, grid + ': a picture in the lightbox did not load');
    assert.ok(l.width > 1.5 * thumbnails[i], `${grid}: the lightbox's picture is ${l.width} px, its thumbnail ${thumbnails[i]}`);
  });
  if (tiles.length > 1) {
    await page.keyboard.press('ArrowRight');
    assert.strictEqual(await page.evaluate(() => window.V2M_LIGHTBOX.index), 1, grid + ': → did not step');
  }
  await page.keyboard.press('Escape');
  assert.strictEqual(await page.isVisible('#lightbox'), false, grid + ': Esc did not close the lightbox');
  return tiles.length;
}

// With report.json's "rendering" section, the headline shows its figures.
async function checkRendering(page) {
  const rendering = report.rendering;
  if (!rendering) {
    assert.strictEqual(await page.$('#psnr'), null, '#psnr without a rendering section');
    return 'none';
  }
  const input = rendering.input_views || rendering.overall;
  assert.strictEqual((await page.textContent('#psnr')).trim(), input.psnr_db.toFixed(2) + ' dB', '#psnr');
  assert.strictEqual((await page.textContent('#textured-coverage')).trim(),
                     (100 * input.textured_coverage).toFixed(2) + ' %', '#textured-coverage');
  if (rendering.held_out)
    assert.strictEqual((await page.textContent('#novel-view-psnr')).trim(), rendering.held_out.psnr_db.toFixed(2) + ' dB');
  return input.psnr_db.toFixed(2) + ' dB';
}

(async () => {
  const started = Date.now();
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
           '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
           '--disable-quic'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
    const errors = [], failed = [], remote = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(e.message));
    page.on('requestfailed', (r) => failed.push(r.url() + ': ' + (r.failure() ? r.failure().errorText : '?')));
    page.on('request', (r) => { if (!/^(file|data|blob):/.test(r.url())) remote.push(r.url()); });
    await page.goto(pathToFileURL(path.resolve(htmlPath)).href, { waitUntil: 'load' });

    // Without ground truth the report has no F-score, and the page shows none.
    const hasTruth = typeof report.headline.f_score === 'number';
    const fScore = hasTruth ? (await page.textContent('#f-score')).trim() : 'none';
    if (hasTruth) assert.strictEqual(fScore, report.headline.f_score.toFixed(4), '#f-score');
    else assert.strictEqual(await page.$('#f-score'), null, '#f-score without ground truth');
    const broken = await page.$$eval('img', (images) => images.filter((i) => !(i.naturalWidth > 0)).map((i) => i.src));
    assert.deepStrictEqual(broken, [], 'pictures that did not load');

    await page.waitForFunction(() => window.V2M_VIEWER_STATUS && window.V2M_VIEWER_STATUS !== 'loading', null,
                               { timeout: 45000 });
    const status = await page.evaluate(() => window.V2M_VIEWER_STATUS);
    assert.strictEqual(status, 'ready', 'viewer status');
    const canvas = await page.$('#viewer-canvas');
    await canvas.scrollIntoViewIfNeeded();
    const shot = await canvas.screenshot();
    if (screenshotPath) fs.writeFileSync(screenshotPath, shot);
    const stats = await pixelStats(page, shot);
    // The background alone is one colour (std 0); the textured model gives tens of grey levels.
    assert.ok(stats.std > 8, `the viewer's canvas looks blank: luminance std ${stats.std.toFixed(2)}`);

    const plots = await checkLayout(page);
    const depthTiles = await checkLightbox(page, 'depth-grid');
    const renderingTiles = await checkLightbox(page, 'rendering-grid');
    const psnr = await checkRendering(page);
    if (pageShotPath) await page.screenshot({ path: pageShotPath, fullPage: true });

    assert.deepStrictEqual(errors, [], 'console errors');
    assert.deepStrictEqual(failed, [], 'failed requests');
    assert.deepStrictEqual(remote, [], 'requests that leave the report folder');
    console.log(`browser_test: viewer ready, canvas ${stats.width}x${stats.height} luminance std ${stats.std.toFixed(1)}, ` +
                `F-score ${fScore}, ${plots} plots, lightbox on ${depthTiles} depth and ${renderingTiles} rendering tiles, ` +
                `PSNR ${psnr}, ${((Date.now() - started) / 1000).toFixed(1)} s`);
  } finally {
    await browser.close();
  }
})().catch((error) => {
  console.error('browser_test: ' + (error && error.stack ? error.stack : error));
  process.exit(1);
});
