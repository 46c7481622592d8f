'use strict';
// The series pages (issue 25's test series): the series list (/series) and a series
// (/series/{id}) with its jobs, their progress and, once every job succeeded, the failure
// envelope's figures and plot. Loaded before app.js, whose helpers (h, api, apiJson, number,
// statusText, fraction, duration, problemBox, download, plotFigure, TERMINAL, POLL_MS) these
// functions call when they run. Text from the server or a user goes in as text, as there.

function createdText(iso) {
  return iso.replace('T', ' ').replace(/\.\d+Z$/, ' UTC');
}

function stressList(doc) {
  return (doc.normal_stresses_kPa || []).map(number).join(', ') + ' kPa';
}

// "100, 300, 500" -> [100, 300, 500] for the series request; an entry that is not a number stays
// text, so that the 422 names it.
function parseStresses(raw) {
  return raw.split(',').map((s) => s.trim()).filter((s) => s !== '').map((s) => {
    const n = Number(s);
    return Number.isFinite(n) ? n : s;
  });
}

async function seriesListPage(app) {
  const q = new URLSearchParams(location.search);
  const params = new URLSearchParams({limit: '20'});
  for (const k of ['status', 'cursor']) if (q.get(k)) params.set(k, q.get(k));
  app.replaceChildren(h('h1', {}, 'Test series'),
      h('p', {class: 'muted'}, 'Each series shears one specimen per normal stress and fits the ' +
        'failure envelope. ', h('a', {href: '/submit'}, 'Submit one'), ' (fill in the normal ' +
        'stresses of the series).'));
  let page;
  try {
    page = await apiJson('/v1/series?' + params);
  } catch (err) {
    app.append(problemBox(err));
    return;
  }
  const rows = page.series.map((s) => {
    const f = fraction(s);
    const peak = s.envelope && s.envelope.peak;
    return h('tr', {'data-series': s.id},
        h('td', {}, createdText(s.created)),
        h('td', {}, h('a', {href: '/series/' + s.id}, s.id)),
        h('td', {}, s.preset ?? '–'), h('td', {class: 'label'}, s.label),
        h('td', {class: 'num'}, stressList(s)), h('td', {}, statusText(s)),
        h('td', {class: 'num'}, !TERMINAL.includes(s.status) && f !== null
                                    ? Math.round(100 * f) + ' %' : ''),
        h('td', {class: 'num'}, peak ? number(peak.phi_deg) : ''),
        h('td', {class: 'num'}, peak ? number(peak.cohesion_kPa) : ''));
  });
  app.append(page.series.length === 0
      ? h('p', {class: 'muted'}, 'No series yet.')
      : h('table', {id: 'series-history'},
          h('thead', {}, h('tr', {}, ['Created', 'Series', 'Preset', 'Label', 'Normal stresses',
                                      'Status', 'Progress', 'Peak φ′ (deg)', 'Peak c′ (kPa)']
                                         .map((t) => h('th', {}, t)))),
          h('tbody', {}, rows)));
  if (page.next_cursor) {
    const next = new URLSearchParams(q);
    next.set('cursor', page.next_cursor);
    app.append(h('div', {class: 'pager'}, h('a', {href: '/series?' + next}, 'Older series →')));
  }
}

function seriesStatusBlock(doc) {
  const p = doc.progress || {};
  const f = fraction(doc);
  const facts = h('dl', {class: 'facts', id: 'status'},
      h('dt', {}, 'Status'), h('dd', {}, statusText(doc)),
      h('dt', {}, 'Jobs'), h('dd', {id: 'job-counts'}, p.jobs_succeeded + ' of ' + p.jobs +
                             ' succeeded, ' + p.jobs_running + ' running, ' + p.jobs_queued +
                             ' queued'));
  if (!TERMINAL.includes(doc.status))
    facts.append(h('dt', {}, 'Progress'),
        h('dd', {id: 'progress'}, f === null ? '–' : Math.round(100 * f) + ' %'),
        h('dt', {}, 'Time left (estimate)'), h('dd', {id: 'eta'}, duration(p.eta_s)));
  facts.append(h('dt', {}, 'Created'), h('dd', {}, doc.created));
  const block = h('section', {}, facts);
  if (f !== null && !TERMINAL.includes(doc.status)) {
    const bar = h('div', {});
    bar.style.width = (100 * f).toFixed(1) + '%';  // CSSOM, allowed by the style-src CSP
    block.append(h('div', {class: 'progress', role: 'progressbar',
                           'aria-valuenow': Math.round(100 * f)}, bar));
  }
  if (doc.links && doc.links.cancel)
    block.append(h('button', {id: 'cancel', onclick: async () => {
      await api(doc.links.cancel, {method: 'POST'});
    }}, 'Cancel the series'));
  if (doc.error) block.append(problemBox({problem: doc.error}));
  return block;
}

function seriesJobsTable(doc) {
  const rows = doc.jobs.map((j) => {
    const f = fraction(j);
    const s = j.summary || {};
    return h('tr', {'data-job': j.id},
        h('td', {class: 'num'}, number(j.normal_stress_kPa)),
        h('td', {}, h('a', {href: '/jobs/' + j.id}, j.id)), h('td', {}, statusText(j)),
        h('td', {class: 'num'}, j.status === 'succeeded' ? '100 %'
                                : f !== null ? Math.round(100 * f) + ' %' : '–'),
        h('td', {class: 'num'}, s.peak_phi_ds_deg !== undefined ? number(s.peak_phi_ds_deg) : ''));
  });
  return h('table', {id: 'series-jobs'},
      h('thead', {}, h('tr', {}, ['Normal stress σn (kPa)', 'Job', 'Status', 'Progress',
                                  'Peak φds (deg)'].map((t) => h('th', {}, t)))),
      h('tbody', {}, rows));
}

// The fitted figures of each state, with their units: a row per state.
function envelopeTable(envelope) {
  const cell = (v) => h('td', {class: 'num'}, number(v));
  const rows = [['peak', 'peak'], ['critical', 'critical state']].map(([key, name]) => {
    const e = envelope[key];
    if (!e) return h('tr', {'data-state': key}, h('td', {}, name),
                     h('td', {colspan: 6, class: 'muted'}, 'not computed'));
    return h('tr', {'data-state': key}, h('td', {}, name), cell(e.phi_deg), cell(e.phi_se_deg),
             cell(e.cohesion_kPa), cell(e.cohesion_se_kPa), cell(e.r2),
             cell(e.through_origin.phi_deg));
  });
  return h('table', {id: 'envelope'},
      h('thead', {}, h('tr', {}, ['Strength', 'φ′ (deg)', 'se φ′ (deg)', 'c′ (kPa)',
                                  'se c′ (kPa)', 'r² (–)', 'φ′ through origin (deg)']
                                     .map((t) => h('th', {}, t)))),
      h('tbody', {}, rows));
}

async function envelopeSections(doc) {
  const downloads = h('p', {class: 'downloads', id: 'downloads'},
      download(doc.links.envelope, 'envelope (JSON)', doc.id + '-envelope.json'), ' ',
      download(doc.links.envelope_csv, 'envelope (CSV)', doc.id + '-envelope.csv'), ' ',
      download(doc.links.export_ags4, 'AGS4', doc.id + '.ags'), ' ',
      download(doc.links.envelope_svg, 'envelope plot (SVG)', doc.id + '-envelope.svg'));
  const plot = await plotFigure({name: 'envelope', link: doc.links.envelope_svg});
  return [h('h2', {}, 'Failure envelope'),
          h('p', {class: 'muted'}, 'τ = c′ + σn tan φ′ by least squares, and τ = σn tan φ′ ' +
            'through the origin; each point is σn tan φds of its job.'),
          envelopeTable(doc.envelope), h('h2', {}, 'Downloads'), downloads,
          h('h2', {}, 'Plot'), h('div', {class: 'plots'}, plot)];
}

async function seriesPage(app, id) {
  let doc;
  try {
    doc = await apiJson('/v1/series/' + id);
  } catch (err) {
    app.replaceChildren(h('h1', {}, 'Series ' + id), problemBox(err));
    return;
  }
  const status = h('div', {id: 'status-holder'}, seriesStatusBlock(doc));
  const jobs = h('div', {id: 'jobs-holder'}, seriesJobsTable(doc));
  const results = h('div', {id: 'results'});
  app.replaceChildren(h('h1', {}, 'Series ', h('code', {}, id)),
      h('p', {id: 'series-label', class: 'label'}, doc.label ? 'Label: ' : '', doc.label),
      h('p', {}, 'Preset ', doc.preset ?? '–', ' · normal stresses ', stressList(doc)),
      status, h('h2', {}, 'Jobs'), jobs, results);
  while (!TERMINAL.includes(doc.status)) {
    await new Promise((r) => setTimeout(r, POLL_MS));
    doc = await apiJson('/v1/series/' + id);
    status.replaceChildren(seriesStatusBlock(doc));
    jobs.replaceChildren(seriesJobsTable(doc));
  }
  if (doc.envelope && doc.links.envelope_svg)
    results.replaceChildren(...await envelopeSections(doc));
  else if (doc.envelope && doc.envelope.error)
    results.replaceChildren(problemBox({problem: {title: 'No envelope',
                                                  detail: doc.envelope.error}}));
}
