// Page entry: loads the wasm module; its start function sees a Window and starts the page.
import init from './inerter-lab.js';
await init({ module_or_path: './inerter-lab_bg.wasm' });

// Offline and updates: sw.js keeps this build for offline use. A newer build installs beside
// it and waits; the page then offers "reload to update" (#sw-update) and only the click
// activates it, so one page never runs files of two builds.
if ('serviceWorker' in navigator) {
  const sw = navigator.serviceWorker;
  const notice = document.getElementById('sw-update');
  const offer = (waiting) => {
    if (!notice) return;
    notice.hidden = false;
    notice.querySelector('button').onclick = () => waiting.postMessage({ type: 'skip-waiting' });
  };
  // Every page of the lab reloads when a new build takes over, the one clicked and any other
  // tab, since their next worker.js or .wasm would come from the new build. The first install
  // (no controller before) reloads nothing.
  let controlled = !!sw.controller;
  sw.addEventListener('controllerchange', () => {
    if (controlled) location.reload();
    controlled = true;
  });
  sw.register('./sw.js').then((reg) => {
    if (reg.waiting && sw.controller) offer(reg.waiting);
    reg.addEventListener('updatefound', () => {
      const w = reg.installing;
      w.addEventListener('statechange', () => { if (w.state === 'installed' && sw.controller) offer(w); });
    });
    // A lab left open for days still learns of a new build when it is looked at again.
    document.addEventListener('visibilitychange', () => {
      if (document.visibilityState === 'visible') reg.update().catch(() => {});
    });
  }, (e) => console.warn('inerter-lab: no offline copy (service worker not registered):', e));
}
