// Opens a coplan view.html in headless Chromium (playwright-core driving the system's chromium),
// moves the time slider as a user would (value + 'input' event) to each requested time, and
// writes what the page shows into a JSON file for tests/cli/test_view.cpp; saves a screenshot.
//   node drive_view.cjs PLAYWRIGHT_CORE_DIR CHROMIUM VIEW.html RESULT.json SCREENSHOT.png T1,T2,...
'use strict';
const [, , playwrightDir, chromiumPath, html, resultPath, screenshot, timesArg] = process.argv;
const fs = require('fs');
const path = require('path');
const { chromium } = require(playwrightDir);

(async () => {
  const browser = await chromium.launch({
    executablePath: chromiumPath,
    // WebGL without a GPU: SwiftShader through ANGLE.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const result = { console: [], pageErrors: [], requests: [], states: [] };
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') result.console.push(m.type() + ': ' + m.text()); });
    page.on('pageerror', (e) => result.pageErrors.push(String(e)));
    page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) result.requests.push(r.url()); });
    await page.goto('file://' + path.resolve(html));
    await page.waitForFunction(() => window.coplanView && window.coplanView.ready, null, { timeout: 30000 });
    const info = await page.evaluate(() => ({
      frameCount: window.coplanView.frameCount, duration: window.coplanView.duration,
      shapeMeshes: window.coplanView.shapeMeshes, recorded: window.coplanView.errors,
      webgl: !!document.querySelector('#view canvas').getContext('webgl2'),
    }));
    Object.assign(result, info);
    const times = timesArg.split(',').map(Number);
    for (const t of times) {
      await page.$eval('#slider', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input', { bubbles: true })); }, t);
      const s = await page.evaluate(() => window.coplanView.state());
      s.requested = t;
      s.sliderValue = Number(await page.$eval('#slider', (el) => el.value));
      result.states.push(s);
    }
    // The screenshot at the middle of the requested times, sphere covers off.
    const mid = times[Math.floor(times.length / 2)];
    await page.$eval('#slider', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input', { bubbles: true })); }, mid);
    await page.screenshot({ path: screenshot });
    // The sphere-cover toggle: clicking it shows them (counted as visible sphere meshes).
    await page.click('#show-spheres');
    result.visibleSpheres = await page.evaluate(() => {
      let n = 0;
      window.coplanView.scene.traverseVisible((o) => { if (o.isMesh && o.userData.coplanSphere) ++n; });
      return n;
    });
    await page.screenshot({ path: screenshot.replace(/\.png$/, '_spheres.png') });
    result.recordedAfter = await page.evaluate(() => window.coplanView.errors);
  } finally {
    await browser.close();
  }
  fs.writeFileSync(resultPath, JSON.stringify(result, null, 1));
})().catch((e) => { console.error('drive_view: ' + (e && e.stack || e)); process.exit(1); });
