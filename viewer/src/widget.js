// pgcad notebook widget: the viewer as an ES module with anywidget's render contract.
//
// Bundled by build.sh (esbuild, format=esm) into python/pgcad/viewer/static/widget.js.
// It is not the widget's _esm: that is the small loader static/widget_loader.js, which
// asks the kernel for this module once per page (a custom message answered with the
// module's bytes), imports it, caches it on globalThis and hands every view to mount().
//
// The model comes from the widget's traits: `glb` (bytes: a DataView in the front end),
// `height` (px), `camera` ({azimuth, elevation, distance} or null), `color_by`,
// `background`.  Each view lives in a shadow root, so several views in one notebook keep
// their own ids and styles and the notebook's CSS does not leak in.  When a view is drawn
// its host element (div.pgcad-widget) has data-pgcad-ready="true" and .pgcadViewer
// (the page's window.pgcadViewer API); on failure data-pgcad-error holds the message.
import {
  CSS, DEFAULTS, MATERIAL, Viewer, WIDGET_CSS, el, loadAndDraw, viewerApi,
} from './viewer.js';

/** The bytes of a binary trait (DataView, typed array or ArrayBuffer) as an ArrayBuffer. */
function bufferOf(value) {
  if (!value) return null;
  if (value instanceof ArrayBuffer) return value;
  if (ArrayBuffer.isView(value)) {
    return value.buffer.slice(value.byteOffset, value.byteOffset + value.byteLength);
  }
  return null;
}

function configOf(model) {
  return Object.assign({}, DEFAULTS, {
    modelBuffer: bufferOf(model.get('glb')),
    camera: model.get('camera') || null,
    colorBy: model.get('color_by') || MATERIAL,
    background: model.get('background') || DEFAULTS.background,
    embedded: true,
  });
}

function message(err) {
  return err && err.message ? err.message : String(err);
}

/** Show the widget's model in `container`; returns the cleanup function. */
export function mount(container, model) {
  const host = el('div', { class: 'pgcad-widget' });
  container.appendChild(host);
  const shadow = host.attachShadow({ mode: 'open' });
  const style = document.createElement('style');
  style.textContent = WIDGET_CSS + CSS;
  const root = el('div', { id: 'pgcad-root' });
  shadow.append(style, root);
  const setHeight = () => { root.style.height = `${Number(model.get('height')) || 480}px`; };
  setHeight();

  let viewer = null;
  const fail = (text) => {
    host.dataset.pgcadError = text;
    if (viewer) {
      viewer.setStatus(`Could not load the model: ${text}`, true);
      viewer.status.classList.remove('pgcad-hidden');
    } else {
      root.appendChild(el('div', { class: 'pgcad-error', style: 'padding:1em' }, text));
    }
  };
  const start = async () => {
    if (viewer) viewer.dispose();
    viewer = null;
    root.replaceChildren();
    host.dataset.pgcadReady = 'false';
    delete host.dataset.pgcadError;
    let current;
    try {
      current = new Viewer(root, configOf(model));
    } catch (err) {
      fail(`could not start WebGL: ${message(err)}`);
      return;
    }
    viewer = current;
    host.pgcadViewer = viewerApi(current);
    try {
      await loadAndDraw(current);
      if (viewer === current) host.dataset.pgcadReady = 'true';
    } catch (err) {
      if (viewer === current) fail(message(err));
    }
  };
  const onColor = () => { if (viewer) viewer.setColorBy(model.get('color_by') || MATERIAL); };
  const onCamera = () => { if (viewer) viewer.setCamera(model.get('camera') || null); };
  model.on('change:glb', start);
  model.on('change:color_by', onColor);
  model.on('change:camera', onCamera);
  model.on('change:height', setHeight);
  start();
  return () => {
    model.off('change:glb', start);
    model.off('change:color_by', onColor);
    model.off('change:camera', onCamera);
    model.off('change:height', setHeight);
    if (viewer) viewer.dispose();
    viewer = null;
    host.remove();
  };
}

export default { render({ model, el: container }) { return mount(container, model); } };
