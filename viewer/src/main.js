// pgcad model viewer: an offline three.js page for glTF/GLB models written by pgcad.
//
// The page's entry: bundled by build.sh (esbuild) into python/pgcad/viewer/static/viewer.js,
// one IIFE with no external requests (the scene itself is viewer.js here, shared with the
// notebook widget's module, widget.js).  Configuration comes from `window.PGCAD_CONFIG`
// (set by the page that includes this script) overridden by URL query parameters:
//
//   modelUrl     URL of the .glb/.gltf to load                  (?model=...)
//   modelBase64  the model itself, base64 (the standalone HTML page)
//   camera       {azimuth, elevation, distance} in degrees / x framing distance
//                                                               (?camera=az,el,df)
//   colorBy      label key to colour by, or "material"          (?colorBy=KEY)
//   ui           false hides the panels (snapshots)             (?ui=0)
//   background   CSS colour of the background                   (?background=...)
//
// Model metadata contract: a shape is a glTF node whose extras are
// {"pgcad": {"id": "...", "type": "FACE|...", "labels": [{key: value}, ...]}};
// GLTFLoader copies node extras into object.userData, so object.userData.pgcad.
//
// When the model is loaded, framed and drawn, window.pgcadReady becomes true (on
// failure window.pgcadError holds the message).  window.pgcadViewer is a small API
// used by the CLI renderer and the browser tests.
import { CSS, PAGE_CSS, Viewer, el, loadAndDraw, readConfig, viewerApi } from './viewer.js';

async function start() {
  const style = document.createElement('style');
  style.textContent = PAGE_CSS + CSS;
  document.head.appendChild(style);
  let root = document.getElementById('pgcad-root');
  if (!root) {
    root = el('div', { id: 'pgcad-root' });
    document.body.appendChild(root);
  }
  const cfg = readConfig();
  window.pgcadReady = false;
  window.pgcadError = null;
  let viewer;
  try {
    viewer = new Viewer(root, cfg);
  } catch (err) {
    window.pgcadError = `could not start WebGL: ${err && err.message ? err.message : err}`;
    root.appendChild(el('div', { class: 'pgcad-error', style: 'padding:1em' }, window.pgcadError));
    return;
  }
  window.pgcadViewer = viewerApi(viewer);
  try {
    await loadAndDraw(viewer);
    window.pgcadReady = true;
    document.documentElement.dataset.pgcadReady = 'true';
  } catch (err) {
    const msg = err && err.message ? err.message : String(err);
    window.pgcadError = msg;
    viewer.setStatus(`Could not load the model: ${msg}`, true);
    viewer.status.classList.remove('pgcad-hidden');
    console.error(err);
  }
}

if (document.readyState === 'loading') {
  document.addEventListener('DOMContentLoaded', start);
} else {
  start();
}
