// Minimal static file server for dist/ on 127.0.0.1 with correct MIME types (wasm, module JS).
// Usage: node serve.mjs DIR [PORT] [SUBPATH]   (PORT 0 = any free port; the URL is printed on
// stdout; SUBPATH such as /inerter-lab/ serves DIR there, as a project page is, and 404s the rest)
import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';

const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.wasm': 'application/wasm', '.css': 'text/css; charset=utf-8', '.json': 'application/json', '.csv': 'text/csv; charset=utf-8',
  '.png': 'image/png', '.webmanifest': 'application/manifest+json', '.svg': 'image/svg+xml', '.txt': 'text/plain; charset=utf-8',
};

export function serve(root, port = 0, subpath = '/') {
  root = path.resolve(root);
  subpath = ('/' + subpath + '/').replace(/\/+/g, '/');
  const server = http.createServer((req, res) => {
    let rel = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    if (rel + '/' === subpath) { res.writeHead(301, { location: subpath }).end(); return; }
    if (!rel.startsWith(subpath)) { res.writeHead(404, { 'content-type': 'text/plain' }).end('not found'); return; }
    rel = '/' + rel.slice(subpath.length);
    if (rel.endsWith('/')) rel += 'index.html';
    const file = path.resolve(root, '.' + rel);
    if (!file.startsWith(root + path.sep) && file !== root) { res.writeHead(403).end(); return; }
    fs.readFile(file, (err, data) => {
      if (err) { res.writeHead(404, { 'content-type': 'text/plain' }).end('not found'); return; }
      res.writeHead(200, { 'content-type': MIME[path.extname(file)] || 'application/octet-stream', 'cache-control': 'no-cache' });
      res.end(data);
    });
  });
  return new Promise((resolve) => server.listen(port, '127.0.0.1', () => resolve(server)));
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const dir = process.argv[2] || 'dist';
  const port = Number(process.argv[3] ?? 8080);
  const sub = process.argv[4] || '/';
  const server = await serve(dir, port, sub);
  console.log(`inerter-lab is served at http://127.0.0.1:${server.address().port}${('/' + sub + '/').replace(/\/+/g, '/')}  (Ctrl-C stops)`);
}
