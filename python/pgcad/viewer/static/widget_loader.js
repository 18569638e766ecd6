// pgcad notebook widget loader: the anywidget _esm of pgcad.viewer's notebook widget.
//
// A few kilobytes instead of the 0.8 MB viewer: the viewer module (static/widget.js) is
// asked from the kernel once per page with a custom message, answered with the module's
// bytes as a binary buffer, imported from a blob URL and cached on globalThis under its
// content hash.  Every further view, in any cell, reuses it and receives only its model
// (the widget's binary `glb` trait).  Written by hand, not bundled.
const HASH = '__PGCAD_VIEWER_HASH__';
const KEY = `__pgcad_viewer_${HASH}`;
const TIMEOUT_MS = 60000;

function loadViewer(model) {
  let pending = globalThis[KEY];
  if (pending) return pending;
  pending = new Promise((resolve, reject) => {
    const onMessage = (msg, buffers) => {
      if (!msg || msg.type !== 'pgcad:viewer-module') return;
      clearTimeout(timer);
      model.off('msg:custom', onMessage);
      if (!buffers || !buffers.length) {
        reject(new Error(msg.error || 'the kernel sent no viewer module'));
        return;
      }
      const url = URL.createObjectURL(new Blob([buffers[0]], { type: 'text/javascript' }));
      import(/* webpackIgnore: true */ /* @vite-ignore */ url)
        .then(resolve, reject)
        .finally(() => URL.revokeObjectURL(url));
    };
    const timer = setTimeout(() => {
      model.off('msg:custom', onMessage);
      reject(new Error('the kernel did not send the viewer module (is it running?)'));
    }, TIMEOUT_MS);
    model.on('msg:custom', onMessage);
    model.send({ type: 'pgcad:viewer-module', hash: HASH });
  });
  globalThis[KEY] = pending;
  pending.catch(() => { if (globalThis[KEY] === pending) delete globalThis[KEY]; });
  return pending;
}

export default {
  async render({ model, el }) {
    const note = document.createElement('div');
    note.textContent = 'Loading the pgcad viewer…';
    note.style.cssText = 'padding:1em;color:#555;font:13px system-ui,sans-serif';
    el.appendChild(note);
    let viewer;
    try {
      viewer = await loadViewer(model);
    } catch (err) {
      note.textContent = `pgcad viewer: ${err && err.message ? err.message : err}; `
        + 'run the cell again with a live kernel';
      note.dataset.pgcadError = 'true';
      return undefined;
    }
    note.remove();
    return viewer.mount(el, model);
  },
};
