// Trunk post_build hook: writes the build's version and file list into sw.js.
// The version is a hash of every file of the build (index.html, JS glue, .wasm, CSS, …) so
// any change to any of them changes sw.js byte for byte, which is what makes a browser
// install the new service worker and the page show "reload to update".
// Usage: node scripts/stamp-sw.mjs [DIR]   (DIR defaults to $TRUNK_STAGING_DIR, else dist)
import crypto from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';

const dir = path.resolve(process.argv[2] || process.env.TRUNK_STAGING_DIR || 'dist');
const swFile = path.join(dir, 'sw.js');

function walk(d, out = []) {
  for (const e of fs.readdirSync(d, { withFileTypes: true })) {
    const p = path.join(d, e.name);
    if (e.isDirectory()) walk(p, out);
    else out.push(path.relative(dir, p).split(path.sep).join('/'));
  }
  return out;
}

const files = walk(dir).filter((f) => f !== 'sw.js').sort();
const hash = crypto.createHash('sha256');
for (const f of files) hash.update(f + '\0').update(fs.readFileSync(path.join(dir, f))).update('\0');
const version = hash.digest('hex').slice(0, 16);

const src = fs.readFileSync(swFile, 'utf8');
const re = /^const BUILD = .*;$/m;
if (!re.test(src)) throw new Error(`${swFile}: no "const BUILD = …;" line to stamp`);
fs.writeFileSync(swFile, src.replace(re, `const BUILD = ${JSON.stringify({ version, files })};`));
console.log(`sw.js stamped: version ${version}, ${files.length} files cached`);
