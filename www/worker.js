// The lab's Web Worker: the same wasm module as the page. Its start function sees a
// DedicatedWorkerGlobalScope, installs the message handler and posts {type: "ready"}.
import init from './inerter-lab.js';
await init({ module_or_path: './inerter-lab_bg.wasm' });
