// Page entry: loads the wasm module; its start function sees a Window and starts the page.
import init from './inerter-lab.js';
await init({ module_or_path: './inerter-lab_bg.wasm' });
