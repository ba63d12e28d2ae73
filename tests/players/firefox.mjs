// Debian's firefox-esr, driven by puppeteer-core over WebDriver BiDi (no browser download),
// for the export tests: one browser and one page for the whole test session.
//
// Reads one JSON request per line on stdin: {"content": HTML or null, "script": JS file path
// or null, "fn": "(arg) => …" source, "arg": any}; sets the page's content (when given), adds
// the script, evaluates fn(arg) and writes one JSON line: {"ok": result} or {"error": text}.
// Writes {"ready": version} once the browser is up. Exits when stdin closes.
import { createInterface } from 'node:readline';
import puppeteer from 'puppeteer-core';

const executablePath = process.argv[2] || '/usr/bin/firefox-esr';
const browser = await puppeteer.launch({
  browser: 'firefox',
  protocol: 'webDriverBiDi',
  executablePath,
  headless: true,
});
const page = await browser.newPage();
process.stdout.write(JSON.stringify({ ready: await browser.version() }) + '\n');

const lines = createInterface({ input: process.stdin });
for await (const line of lines) {
  if (!line.trim()) continue;
  let reply;
  try {
    const req = JSON.parse(line);
    if (req.content != null) await page.setContent(req.content);
    if (req.script) await page.addScriptTag({ path: req.script });
    const result = await page.evaluate(`(${req.fn})(${JSON.stringify(req.arg ?? null)})`);
    reply = { ok: result };
  } catch (err) {
    reply = { error: String(err && err.stack ? err.stack : err) };
  }
  process.stdout.write(JSON.stringify(reply) + '\n');
}
await browser.close();
