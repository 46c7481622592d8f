'use strict';
// The shearbox pages: the job history (/), a job (/jobs/{id}) and the submit form (/submit),
// each rendered from the API (/v1/...); the series pages are in series.js. Everything from the server or a user goes into the page
// as text (textContent), never as markup; the plots are the server's own SVG documents. With a
// server --token, the token is asked for once, kept in this tab's session storage and sent as
// the Authorization header; it never goes into a URL.

const TOKEN_KEY = 'shearbox-token';
const POLL_MS = 1000;

// An element with attributes ("on..." keys are event handlers) and children (strings become
// text nodes).
function h(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === null || v === undefined || v === false) continue;
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat()) {
    if (c === null || c === undefined) continue;
    e.append(c instanceof Node ? c : String(c));
  }
  return e;
}

function askToken(rejected) {
  const dialog = document.getElementById('token-dialog');
  const input = document.getElementById('token-input');
  document.getElementById('token-error').textContent = rejected ? 'The token was not accepted.' : '';
  return new Promise((resolve) => {
    dialog.addEventListener('close', () => {
      sessionStorage.setItem(TOKEN_KEY, input.value);
      input.value = '';
      resolve();
    }, {once: true});
    dialog.showModal();
  });
}

// fetch() with the bearer token; a 401 asks for the token and tries again.
async function api(path, options = {}) {
  for (;;) {
    const headers = new Headers(options.headers || {});
    const token = sessionStorage.getItem(TOKEN_KEY);
    if (token) headers.set('Authorization', 'Bearer ' + token);
    const res = await fetch(path, {...options, headers});
    if (res.status !== 401) return res;
    await askToken(Boolean(token));
  }
}

async function apiJson(path) {
  const res = await api(path);
  const body = await res.json();
  if (!res.ok) throw Object.assign(new Error(body.detail || res.statusText), {problem: body});
  return body;
}

function number(v) {
  if (v === null || v === undefined) return '–';
  if (typeof v === 'boolean') return v ? 'yes' : 'no';
  if (typeof v !== 'number') return String(v);
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(3);
  return String(Number(v.toPrecision(4)));
}

// The unit of a spec field from its name's suffix (MODEL.md §9: the unit is in the name).
function unitOf(name) {
  const units = [['_kg_m3', 'kg/m³'], ['_mm_per_min', 'mm/min'], ['_mm', 'mm'], ['_kPa', 'kPa'],
                 ['_GPa', 'GPa'], ['_deg', 'deg'], ['_s', 's'], ['_N', 'N'], ['_J', 'J']];
  for (const [suffix, unit] of units) if (name.endsWith(suffix)) return unit;
  return '–';
}

function statusText(doc) {
  return h('span', {class: 'status status-' + doc.status, 'data-status': doc.status}, doc.status);
}

function fraction(doc) {
  const p = doc.progress || {};
  const f = p.overall_fraction ?? p.fraction;
  return typeof f === 'number' ? f : null;
}

function duration(s) {
  if (typeof s !== 'number') return '–';
  if (s < 90) return Math.round(s) + ' s';
  return Math.floor(s / 60) + ' min ' + Math.round(s % 60) + ' s';
}

function problemBox(err) {
  const p = err.problem || {title: 'Request failed', detail: String(err.message || err)};
  return h('div', {class: 'problem', role: 'alert'}, h('strong', {}, p.title || 'Error'),
           p.detail ? ': ' + p.detail : '');
}

// A download link that carries the token in a header: fetched, then saved from a blob URL.
function download(href, text, filename) {
  const a = h('a', {href, download: filename}, text);
  a.addEventListener('click', async (ev) => {
    if (!sessionStorage.getItem(TOKEN_KEY)) return;  // a plain link will do
    ev.preventDefault();
    const res = await api(href);
    const url = URL.createObjectURL(await res.blob());
    const save = h('a', {href: url, download: filename});
    document.body.append(save);
    save.click();
    save.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  });
  return a;
}

// ---- the job history ----------------------------------------------------------------------

async function historyPage(app) {
  const q = new URLSearchParams(location.search);
  const select = (name, options) => h('select', {name, id: 'filter-' + name},
      h('option', {value: ''}, 'any'),
      options.map((o) => h('option', {value: o, selected: q.get(name) === o}, o)));
  const presets = (await apiJson('/v1/presets')).presets.map((p) => p.name);
  const filters = h('form', {class: 'filters', method: 'get', action: '/'},
      h('div', {}, h('label', {for: 'filter-status'}, 'Status'),
        select('status', ['queued', 'running', 'succeeded', 'failed', 'cancelled'])),
      h('div', {}, h('label', {for: 'filter-preset'}, 'Preset'), select('preset', presets)),
      h('div', {}, h('label', {for: 'filter-label'}, 'Label (exact)'),
        h('input', {name: 'label', id: 'filter-label', value: q.get('label') || ''})),
      h('button', {type: 'submit'}, 'Filter'), h('a', {href: '/'}, 'Clear'));
  const params = new URLSearchParams({limit: '20'});
  for (const k of ['status', 'preset', 'label', 'cursor']) if (q.get(k)) params.set(k, q.get(k));
  app.replaceChildren(h('h1', {}, 'Job history'),
      h('p', {class: 'muted'}, 'The jobs of a test series are listed here too; ',
        h('a', {href: '/series', id: 'series-link'}, 'the series and their envelopes'), '.'),
      filters);
  let page;
  try {
    page = await apiJson('/v1/jobs?' + params);
  } catch (err) {
    app.append(problemBox(err));
    return;
  }
  const rows = page.jobs.map((j) => {
    const f = fraction(j);
    const s = j.summary || {};
    return h('tr', {'data-job': j.id},
        h('td', {}, j.created.replace('T', ' ').replace(/\.\d+Z$/, ' UTC')),
        h('td', {}, h('a', {href: '/jobs/' + j.id}, j.id),
          j.series_id ? [' ', h('a', {href: '/series/' + j.series_id, class: 'series'},
                                '(series)')] : null),
        h('td', {}, j.preset ?? '–'), h('td', {class: 'label'}, j.label),
        h('td', {}, statusText(j)),
        h('td', {class: 'num'}, j.status === 'running' && f !== null ? Math.round(100 * f) + ' %'
                                                                    : ''),
        h('td', {class: 'num'}, s.peak_phi_ds_deg !== undefined ? number(s.peak_phi_ds_deg) : ''));
  });
  app.append(page.jobs.length === 0
      ? h('p', {class: 'muted'}, 'No jobs match. ', h('a', {href: '/submit'}, 'Submit one.'))
      : h('table', {id: 'history'},
          h('thead', {}, h('tr', {}, ['Created', 'Job', 'Preset', 'Label', 'Status', 'Progress',
                                      'Peak φds (deg)'].map((t) => h('th', {}, t)))),
          h('tbody', {}, rows)));
  const pager = h('div', {class: 'pager'});
  if (q.get('cursor')) {
    const first = new URLSearchParams(q);
    first.delete('cursor');
    pager.append(h('a', {href: '/?' + first}, '← Newest'));
  }
  if (page.next_cursor) {
    const next = new URLSearchParams(q);
    next.set('cursor', page.next_cursor);
    pager.append(h('a', {href: '/?' + next, id: 'older'}, 'Older jobs →'));
  }
  app.append(pager);
}

// ---- one job ------------------------------------------------------------------------------

function specTable(request) {
  const rows = [];
  for (const [group, fields] of Object.entries(request || {})) {
    if (fields === null || typeof fields !== 'object' || Array.isArray(fields)) continue;
    for (const [name, value] of Object.entries(fields))
      rows.push(h('tr', {}, h('td', {}, group + '.' + name),
                  h('td', {class: 'num'}, Array.isArray(value) ? value.join(', ') : number(value)),
                  h('td', {}, unitOf(name))));
  }
  return h('table', {id: 'spec'}, h('thead', {}, h('tr', {}, h('th', {}, 'Field'),
           h('th', {}, 'Value'), h('th', {}, 'Unit'))), h('tbody', {}, rows));
}

const TERMINAL = ['succeeded', 'failed', 'cancelled'];

function statusBlock(doc) {
  const p = doc.progress || {};
  const f = fraction(doc);
  const facts = h('dl', {class: 'facts', id: 'status'},
      h('dt', {}, 'Status'), h('dd', {}, statusText(doc)));
  if (!TERMINAL.includes(doc.status))  // live progress while it waits or runs
    facts.append(h('dt', {}, 'Stage'), h('dd', {id: 'stage'}, p.stage ?? '–'),
        h('dt', {}, 'Progress'), h('dd', {id: 'progress'}, f === null ? '–' : Math.round(100 * f) + ' %'),
        h('dt', {}, 'Shear displacement'),
        h('dd', {}, typeof p.displacement_mm === 'number' ? number(p.displacement_mm) + ' mm' : '–'),
        h('dt', {}, 'Time left (estimate)'), h('dd', {id: 'eta'}, duration(p.eta_s)));
  facts.append(h('dt', {}, 'Created'), h('dd', {}, doc.created), h('dt', {}, 'Started'),
      h('dd', {}, doc.started ?? '–'), h('dt', {}, 'Finished'), h('dd', {}, doc.finished ?? '–'),
      h('dt', {}, 'Attempt'), h('dd', {}, String(doc.attempt)));
  const block = h('section', {}, facts);
  if (f !== null && !TERMINAL.includes(doc.status))
    block.append(h('div', {class: 'progress', role: 'progressbar', 'aria-valuenow':
                           Math.round(100 * f)}, h('div', {style: null})));
  const bar = block.querySelector('.progress > div');
  if (bar) bar.style.width = (100 * f).toFixed(1) + '%';  // CSSOM, allowed by the style-src CSP
  if (doc.links && doc.links.cancel)
    block.append(h('button', {id: 'cancel', onclick: async () => {
      await api(doc.links.cancel, {method: 'POST'});
    }}, 'Cancel the job'));
  if (doc.error) block.append(problemBox({problem: doc.error}));
  return block;
}

async function inlineSvg(href) {
  const res = await api(href);
  const text = await res.text();
  const parsed = new DOMParser().parseFromString(text, 'image/svg+xml');
  if (!res.ok || parsed.querySelector('parsererror')) return h('p', {class: 'error'}, 'plot failed');
  return document.importNode(parsed.documentElement, true);
}

async function plotFigure(plot) {
  const fig = h('figure', {class: 'plot', 'data-plot': plot.name});
  fig.append(await inlineSvg(plot.link),
             h('figcaption', {class: 'caption'}, 'Download ',
               download(plot.link, plot.name + '.svg', plot.name + '.svg')));
  return fig;
}

async function plotsSection(id) {
  const list = (await apiJson('/v1/jobs/' + id + '/plots')).plots;
  const section = h('section', {id: 'plots'}, h('h2', {}, 'Plots'));
  const snapshot = (p) => /_(\d+)$/.exec(p.name);
  const curves = h('div', {class: 'plots'});
  for (const p of list.filter((p) => !snapshot(p) && !p.name.startsWith('rose_')))
    curves.append(await plotFigure(p));
  section.append(curves);
  const snaps = [...new Set(list.filter(snapshot).map((p) => Number(snapshot(p)[1])))];
  if (snaps.length > 0) {
    const holder = h('div', {class: 'plots', id: 'snapshot-plots'});
    const show = async (k) => {
      const figs = [];
      for (const p of list.filter((p) => snapshot(p) && Number(snapshot(p)[1]) === k))
        figs.push(await plotFigure(p));
      holder.replaceChildren(...figs);
    };
    const titles = new Map(list.filter(snapshot).map((p) => [Number(snapshot(p)[1]), p.title]));
    const pick = h('select', {id: 'snapshot', onchange: (ev) => show(Number(ev.target.value))},
        snaps.map((k) => h('option', {value: k}, 'snapshot ' + k + ': ' +
                           (titles.get(k) || '').replace(/^.* at /, ''))));
    section.append(h('h2', {}, 'Strain fields and marked columns'),
                   h('label', {for: 'snapshot'}, 'Snapshot '), pick, holder);
    pick.value = String(snaps[snaps.length - 1]);
    await show(snaps[snaps.length - 1]);
  }
  const roses = list.filter((p) => p.name.startsWith('rose_'));
  if (roses.length > 0) {
    const holder = h('div', {class: 'plots'});
    for (const p of roses) holder.append(await plotFigure(p));
    section.append(h('h2', {}, 'Contact fabric at peak'), holder);
  }
  return section;
}

async function resultsSections(doc) {
  const params = (await apiJson('/v1/jobs/' + doc.id + '/parameters')).parameters;
  const rows = Object.entries(params).map(([name, p]) => h('tr', {},
      h('td', {}, name), h('td', {class: 'num'}, number(p.value)), h('td', {}, p.unit || '–')));
  const downloads = h('p', {class: 'downloads', id: 'downloads'});
  const names = {curves: 'curves (JSON)', curves_csv: 'curves (CSV)', parameters: 'parameters',
                 bands: 'bands', fields: 'strain fields', columns: 'marked columns',
                 export_ags4: 'AGS4', plots: 'plot list'};
  for (const [key, href] of Object.entries(doc.links || {})) {
    if (key === 'self' || key === 'cancel' || key === 'series') continue;
    const ext = key.endsWith('_csv') ? '.csv' : key === 'export_ags4' ? '.ags' : '.json';
    downloads.append(download(href, names[key] || key, doc.id + '-' + key + ext), ' ');
  }
  // The key results first (the status document's summary), with their units.
  const key = h('dl', {class: 'facts', id: 'summary'});
  for (const [name, value] of Object.entries(doc.summary || {})) {
    const unit = params[name] && params[name].unit ? ' ' + params[name].unit : '';
    key.append(h('dt', {}, name), h('dd', {}, number(value) + unit));
  }
  return [h('h2', {}, 'Key results'), key, h('h2', {}, 'Downloads'), downloads,
          await plotsSection(doc.id),
          h('h2', {}, 'Derived parameters'),
          h('table', {id: 'parameters'}, h('thead', {}, h('tr', {}, h('th', {}, 'Parameter'),
            h('th', {}, 'Value'), h('th', {}, 'Unit'))), h('tbody', {}, rows))];
}

async function jobPage(app, id) {
  let doc;
  try {
    doc = await apiJson('/v1/jobs/' + id);
  } catch (err) {
    app.replaceChildren(h('h1', {}, 'Job ' + id), problemBox(err));
    return;
  }
  const title = h('h1', {}, 'Job ', h('code', {}, id));
  const label = h('p', {id: 'job-label', class: 'label'}, doc.label ? 'Label: ' : '', doc.label);
  const status = h('div', {id: 'status-holder'}, statusBlock(doc));
  app.replaceChildren(title, label, h('p', {}, 'Preset ', doc.preset ?? '–',
      doc.series_id ? [' · one job of ', h('a', {href: '/series/' + doc.series_id, id: 'job-series'},
                                          'series ' + doc.series_id)] : null), status);
  const results = h('div', {id: 'results'});
  app.append(results, h('h2', {}, 'Specimen, material and test'), specTable(doc.request));
  while (!TERMINAL.includes(doc.status)) {
    await new Promise((r) => setTimeout(r, POLL_MS));
    doc = await apiJson('/v1/jobs/' + id);
    status.replaceChildren(statusBlock(doc));
  }
  if (doc.status === 'succeeded') results.replaceChildren(...await resultsSections(doc));
  document.body.dataset.ready = 'true';
}

// ---- the submit form ----------------------------------------------------------------------

const FORM_FIELDS = [
  ['normal_stress', '/test/normal_stress_kPa', 'Normal stress σn', 'kPa'],
  ['friction', '/material/friction', 'Particle friction μ', '–'],
  ['box_length', '/specimen/box_length_mm', 'Box length', 'mm'],
  ['box_height', '/specimen/box_height_mm', 'Box height', 'mm'],
  ['max_displacement', '/test/max_displacement_mm', 'Shear displacement', 'mm'],
  ['seed', '/seed', 'Seed', '–'],
  ['label', '/label', 'Label', ''],
];

// A short hash of the request: the same form sent twice is one job (the Idempotency-Key), a
// corrected form is a new one.
function hashText(text) {
  let x = 0x811c9dc5;
  for (let i = 0; i < text.length; ++i) x = Math.imul(x ^ text.charCodeAt(i), 0x01000193) >>> 0;
  return x.toString(16);
}

function pointerGet(obj, pointer) {
  return pointer.split('/').slice(1).reduce((o, k) => (o == null ? undefined : o[k]), obj);
}

function pointerSet(obj, pointer, value) {
  const keys = pointer.split('/').slice(1);
  let o = obj;
  for (const k of keys.slice(0, -1)) o = (o[k] = o[k] || {});
  o[keys[keys.length - 1]] = value;
}

// A series instead of one job: one job per normal stress, the envelope fitted over them.
function seriesField() {
  return h('div', {class: 'field', 'data-pointer': '/normal_stresses_kPa'},
      h('label', {for: 'f-series'}, 'Series: normal stresses (kPa, comma-separated; leave the ' +
        'normal stress above empty)'),
      h('input', {id: 'f-series', name: 'series', type: 'text', autocomplete: 'off',
                  placeholder: 'one job only'}),
      h('p', {class: 'error', id: 'error-series'}));
}

async function submitPage(app) {
  const presets = (await apiJson('/v1/presets')).presets;
  const preset = h('select', {id: 'preset', name: 'preset'},
      presets.map((p) => h('option', {value: p.name, selected: p.name === 'D'}, p.name)));
  const general = h('div', {id: 'form-errors'});
  const fields = FORM_FIELDS.map(([key, pointer, text, unit]) => h('div', {class: 'field',
      'data-pointer': pointer}, h('label', {for: 'f-' + key}, text + (unit ? ' (' + unit + ')' : '')),
      h('input', {id: 'f-' + key, name: key, type: key === 'label' ? 'text' : 'number',
                  step: 'any', autocomplete: 'off'}),
      h('p', {class: 'error', id: 'error-' + key})));
  const placeholders = () => {
    const spec = presets.find((p) => p.name === preset.value).spec;
    for (const [key, pointer] of FORM_FIELDS) {
      const v = pointerGet(spec, pointer);
      document.getElementById('f-' + key).placeholder = v === undefined || v === '' ? '' : String(v);
    }
  };
  preset.addEventListener('change', placeholders);
  const key = (crypto.randomUUID ? crypto.randomUUID() : String(Math.random()).slice(2));
  const form = h('form', {class: 'job', id: 'submit-form', novalidate: true},
      h('div', {class: 'field'}, h('label', {for: 'preset'}, 'Preset (the paper\'s simulations A–K)'),
        preset),
      h('p', {class: 'muted'}, 'Empty fields keep the preset\'s value (shown greyed).'),
      fields, seriesField(), general, h('button', {type: 'submit', id: 'submit'}, 'Submit'));
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    for (const f of form.querySelectorAll('.field')) f.classList.remove('invalid');
    for (const e of form.querySelectorAll('.error')) e.textContent = '';
    general.replaceChildren();
    const body = {preset: preset.value};
    for (const [k, pointer] of FORM_FIELDS) {
      const raw = document.getElementById('f-' + k).value.trim();
      if (raw === '') continue;
      const n = Number(raw);
      pointerSet(body, pointer, k !== 'label' && Number.isFinite(n) ? n : raw);
    }
    const stresses = document.getElementById('f-series').value.trim();
    if (stresses !== '') body.normal_stresses_kPa = parseStresses(stresses);
    const res = await api(stresses !== '' ? '/v1/series' : '/v1/jobs',
                          {method: 'POST', body: JSON.stringify(body),
        headers: {'Content-Type': 'application/json',
                  'Idempotency-Key': key + '-' + hashText(JSON.stringify(body))}});
    const doc = await res.json();
    if (res.ok) {
      location.assign((stresses !== '' ? '/series/' : '/jobs/') + doc.id);
      return;
    }
    const unplaced = [];
    for (const e of doc.errors || []) {
      const field = [...form.querySelectorAll('.field[data-pointer]')].find((f) =>
          e.pointer === f.dataset.pointer || (e.pointer || '').startsWith(f.dataset.pointer + '/'));
      if (!field) {
        unplaced.push(e);
        continue;
      }
      field.classList.add('invalid');
      const p = field.querySelector('.error');
      p.textContent = (p.textContent ? p.textContent + ' ' : '') + e.detail;
    }
    general.append(problemBox({problem: doc}));
    for (const e of unplaced)
      general.append(h('p', {class: 'error'}, (e.pointer || e.parameter || '') + ': ' + e.detail));
  });
  app.replaceChildren(h('h1', {}, 'Submit a job or a series'), form);
  placeholders();
}

// ---- routing ------------------------------------------------------------------------------

async function main() {
  const app = document.getElementById('app');
  const job = /^\/jobs\/([^/]+)$/.exec(location.pathname);
  const series = /^\/series\/([^/]+)$/.exec(location.pathname);
  try {
    if (location.pathname === '/') await historyPage(app);
    else if (location.pathname === '/submit') await submitPage(app);
    else if (job) await jobPage(app, decodeURIComponent(job[1]));
    else if (location.pathname === '/series') await seriesListPage(app);
    else if (series) await seriesPage(app, decodeURIComponent(series[1]));
    else app.replaceChildren(h('h1', {}, 'Not found'));
  } catch (err) {
    app.append(problemBox(err));
  }
  document.body.dataset.ready = 'true';
}

main();
