// Drives the web build in headless Chromium through the DevTools protocol (puppeteer-core)
// for tests/web.rs, which judges what this writes:
//   node web_check.mjs URL OUT_DIR DROP_FILE PICK_FILE
// OUT_DIR receives the screenshots (first_NN.png every half second up to 10 s after the
// page's load event, then one after each step) and report.json: the console's messages
// and page errors with their times, failed requests, the shots' times, the frame
// intervals while the reference converges, and the page's local storage.
import puppeteer from 'puppeteer-core';
import { writeFileSync, readFileSync } from 'node:fs';
import { basename, join } from 'node:path';

const [url, out, dropFile, pickFile] = process.argv.slice(2);
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
const sleep = ms => new Promise(r => setTimeout(r, ms));

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--window-size=1280,800'],
});
const report = { console: [], pageErrors: [], failed: [], shots: [], steps: [] };
let t0 = Date.now();
const now = () => (Date.now() - t0) / 1000;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  page.on('console', m => report.console.push({ t: now(), type: m.type(), text: m.text() }));
  page.on('pageerror', e => report.pageErrors.push({ t: now(), text: String(e.message || e) }));
  page.on('requestfailed', r => report.failed.push(`${r.url()}: ${r.failure()?.errorText}`));
  page.on('response', r => { if (r.status() >= 400) report.failed.push(`${r.url()}: ${r.status()}`); });

  const shot = async name => {
    const path = join(out, `${name}.png`);
    await page.screenshot({ path });
    return path;
  };
  // What the console said after `since` (seconds), waiting up to `ms` for `pattern`.
  const waitFor = async (pattern, since, ms) => {
    const end = Date.now() + ms;
    while (Date.now() < end) {
      const hit = report.console.find(m => m.t >= since && pattern.test(m.text));
      if (hit) return hit;
      await sleep(100);
    }
    return null;
  };
  const step = async (name, act, pattern, ms = 15000, after = 1500) => {
    const since = now();
    let error = null;
    try { await act(); } catch (e) { error = String(e.message || e); }
    const seen = pattern ? await waitFor(pattern, since, ms) : null;
    await sleep(after);
    const path = await shot(`step_${report.steps.length}_${name.replace(/\W+/g, '_')}`);
    report.steps.push({ name, t: since, error, seen: seen?.text ?? null, shot: path });
  };

  t0 = Date.now();
  await page.goto(url, { waitUntil: 'load' });
  report.loaded = now();
  // The first view: a screenshot every half second for 10 s after the load event (a
  // screenshot waits for the page's next frame, so a half second that passed while one
  // was taken is skipped).
  const loadedAt = Date.now();
  for (let i = 1; ; i++) {
    i = Math.max(i, Math.ceil((Date.now() - loadedAt) / 500));
    if (i > 20) break;
    await sleep(Math.max(0, loadedAt + i * 500 - Date.now()));
    const t = now();
    report.shots.push({ t, after_load: (Date.now() - loadedAt) / 1000,
                        path: await shot(`first_${String(i).padStart(2, '0')}`) });
  }
  // The frame interval while the reference converges: animation frames over 3 s (the
  // page's main thread runs the app's frames, so a long frame delays the next one).
  report.frames = await page.evaluate(() => new Promise(done => {
    const ts = [];
    const tick = t => { ts.push(t); if (t - ts[0] < 3000) requestAnimationFrame(tick); else done(ts); };
    requestAnimationFrame(tick);
  }));

  // A click on the first pane opens the inspector on the texel under it.
  const [px, py] = (process.env.PANE_CLICK || '580,400').split(',').map(Number);
  await step('click a pane', () => page.mouse.click(px, py), /window inspector opened/);
  await step('close inspector', () => page.keyboard.press('i'), /window inspector closed/, 20000);
  // Every window from its shortcut, each closed again before the next. An open window
  // settles as long as the other steps (its measurement starts: the console would show
  // its errors); only the console is read after a close, so its screenshot is taken
  // soon, but for the last one, the picture the drop below is compared with.
  const windows = [['p', 'plot'], ['c', 'cost curve'], ['l', 'shadows'], ['r', 'parallax'],
                   ['a', 'colour'], ['e', 'environment'], ['m', 'shimmer'], ['F1', 'help']];
  for (const [n, [key, name]] of windows.entries()) {
    await step(`open ${name}`, () => page.keyboard.press(key),
               new RegExp(`window ${name} opened`), 20000);
    // A window's first measurement may hold the page for seconds (docs/web.md): the key
    // is handled once it is done.
    await step(`close ${name}`, () => page.keyboard.press(key),
               new RegExp(`window ${name} closed`), 20000,
               n + 1 === windows.length ? 1500 : 300);
  }

  // A dropped file: a drop event on the canvas carrying the file's bytes.
  const bytes = readFileSync(dropFile).toString('base64');
  const dropName = basename(dropFile);
  await step(`drop ${dropName}`, () => page.evaluate((b64, name) => {
    const raw = Uint8Array.from(atob(b64), c => c.charCodeAt(0));
    const dt = new DataTransfer();
    dt.items.add(new File([raw], name, { type: 'image/png' }));
    const canvas = document.getElementById('ndfscope');
    for (const type of ['dragenter', 'dragover', 'drop']) {
      canvas.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    }
  }, bytes, dropName), new RegExp(dropName.replace('.', '\\.')), 30000, 6000);

  // File > Open (Ctrl+O): the browser's picker, given the file as a user chooses it
  // (the input element's files set through the DevTools protocol).
  const pickName = basename(pickFile);
  await step(`pick ${pickName}`, async () => {
    const chooser = page.waitForFileChooser({ timeout: 5000 }).catch(() => null);
    await page.keyboard.down('Control');
    await page.keyboard.press('o');
    await page.keyboard.up('Control');
    const c = await chooser;
    if (c) {
      await c.accept([pickFile]);
    } else {
      // No transient activation: rfd shows its own dialog; set its input's file.
      const input = await page.waitForSelector('#rfd-input', { timeout: 5000 });
      await input.uploadFile(pickFile);
    }
  }, new RegExp(pickName.replace('.', '\\.')), 30000, 6000);

  // Settings persist in local storage: eframe saves them when the canvas loses focus.
  await page.evaluate(() => { const c = document.getElementById('ndfscope'); c.focus(); c.blur(); });
  await sleep(1000);
  report.storage = await page.evaluate(() => Object.fromEntries(
    Object.keys(localStorage).map(k => [k, localStorage.getItem(k)])));

  // Lessons, last (a lesson sets the panes and the map): the menu's first lesson.
  const [lx, ly] = (process.env.LESSON_ITEM || '200,40').split(',').map(Number);
  await step('lesson 1 from the menu', async () => {
    await page.mouse.click(170, 12);
    await sleep(1000);
    await page.mouse.click(lx, ly);
  }, /lesson step 1 of/, 15000, 3000);

} catch (e) {
  report.driverError = String(e.stack || e);
} finally {
  await browser.close();
  writeFileSync(join(out, 'report.json'), JSON.stringify(report, null, 1));
}
