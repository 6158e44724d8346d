// evoi serve's page script: draws the domain and each question as SVG, sends the answers to the
// server's API (which holds the session), and shows the belief, the answers and the final plan.
'use strict';
(() => {
  const token = new URLSearchParams(location.search).get('token') || '';
  const OPTION_COLOURS = ['#0072B2', '#D55E00', '#009E73', '#CC79A7', '#E69F00', '#56B4E9', '#8B4513', '#444444'];
  const FEATURE_COLOURS = ['#f3d17a', '#a6d8f0', '#d3c0f0', '#f7c59f', '#b9e4a8', '#f4b6c2', '#c8d6a0', '#dddddd'];
  const SVG = 'http://www.w3.org/2000/svg';
  // Past this many candidates, the belief is drawn as one column per candidate, and only the
  // most likely are listed by name.
  const BELIEF_ROWS = 20;
  const BELIEF_LISTED = 10;
  const BELIEF_COLUMNS = 2000;
  const $ = (id) => document.getElementById(id);
  let domain = null;
  let state = null;
  let uid = 0;

  function el(name, attrs, parent) {
    const e = document.createElementNS(SVG, name);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (parent) parent.appendChild(e);
    return e;
  }

  function html(tag, attrs, text, parent) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (text !== undefined && text !== null) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }

  async function api(method, path, body) {
    const init = { method, headers: { 'X-Evoi-Token': token } };
    if (body !== undefined) {
      init.headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    const response = await fetch(path, init);
    let data;
    try {
      data = await response.json();
    } catch (e) {
      throw new Error(`the server answered ${response.status} without JSON`);
    }
    if (!response.ok) {
      const error = new Error(data.error || `the server answered ${response.status}`);
      error.status = response.status;
      error.state = data.state;
      throw error;
    }
    return data;
  }

  function showError(message) {
    $('error').hidden = !message;
    $('error').textContent = message || '';
  }

  function setBusy(on, message) {
    document.body.dataset.state = on ? 'busy' : 'ready';
    for (const b of document.querySelectorAll('button')) b.disabled = on || b.dataset.off === '1';
    $('busy').textContent = on ? message : '';
  }

  // Runs `work` (which returns the next state) with the buttons off, then shows its state or
  // its error.
  async function busyWith(message, work) {
    if (document.body.dataset.state === 'busy') return;
    setBusy(true, message);
    try {
      state = await work();
      showError(null);
      render();
    } catch (e) {
      // An answer to a question answered meanwhile (in another tab): the server sends the
      // question open now.
      if (e.state) {
        state = e.state;
        render();
      }
      showError(e.message);
    } finally {
      setBusy(false);
    }
  }

  const act = (method, path, body, message) => busyWith(message, () => api(method, path, body));

  const sessionPath = () => `/api/sessions/${state.session}`;
  const answer = (a) =>
    act('POST', `${sessionPath()}/answer`, { answer: a, round: state.question.round }, 'Choosing the next question…');

  // Cell colours: by feature, or by one candidate's reward (or the belief's expected reward).
  function cellFills() {
    const g = domain.grid;
    const fills = new Array(g.width * g.height).fill('#ffffff');
    const mode = document.querySelector('input[name=shade]:checked').value;
    if (mode === 'features' || g.rewards.length === 0) {
      g.features.forEach((f, i) => {
        for (const [x, y] of f.cells) fills[y * g.width + x] = FEATURE_COLOURS[i % FEATURE_COLOURS.length];
      });
      return fills;
    }
    const who = Number($('shade-candidate').value);
    const values = new Array(fills.length).fill(0);
    g.rewards.forEach((row, r) => {
      const weight = who < 0 ? state.belief[r] : (r === who ? 1 : 0);
      if (weight > 0) row.forEach((v, c) => { values[c] += weight * v; });
    });
    const scale = values.reduce((m, v) => Math.max(m, Math.abs(v)), 0) || 1;
    values.forEach((v, c) => {
      const t = Math.min(1, Math.abs(v) / scale);
      const mix = (a, b) => Math.round(255 + (b - 255) * t);
      if (v > 0) fills[c] = `rgb(${mix(255, 40)},${mix(255, 160)},${mix(255, 70)})`;
      if (v < 0) fills[c] = `rgb(${mix(255, 210)},${mix(255, 50)},${mix(255, 40)})`;
    });
    return fills;
  }

  // The grid with paths drawn on it, each [{cells, colour}], steps numbered in order.
  function drawGrid(paths, maxSize, label) {
    const g = domain.grid;
    const size = Math.max(10, Math.min(56, Math.floor(maxSize / Math.max(g.width, g.height))));
    const pad = 2;
    const width = g.width * size + 2 * pad;
    const height = g.height * size + 2 * pad;
    const svg = el('svg', { width, height, viewBox: `0 0 ${width} ${height}`, role: 'img', 'aria-label': label });
    const X = (x) => pad + x * size;
    const Y = (y) => pad + (g.height - 1 - y) * size;
    const hatch = `hatch-${++uid}`;
    const pattern = el('pattern', { id: hatch, width: 6, height: 6, patternUnits: 'userSpaceOnUse', patternTransform: 'rotate(45)' }, el('defs', {}, svg));
    el('line', { x1: 0, y1: 0, x2: 0, y2: 6, stroke: '#555', 'stroke-width': 1.5 }, pattern);
    const fills = cellFills();
    for (let y = 0; y < g.height; y++) {
      for (let x = 0; x < g.width; x++) {
        el('rect', { x: X(x), y: Y(y), width: size, height: size, fill: fills[y * g.width + x], stroke: '#bbb', 'stroke-width': 1, class: 'cell', 'data-x': x, 'data-y': y }, svg);
      }
    }
    for (const [x, y] of g.terminal) {
      el('rect', { x: X(x), y: Y(y), width: size, height: size, fill: `url(#${hatch})`, opacity: 0.45, class: 'terminal' }, svg);
    }
    // S marks where the options start (a trajectory query's start may not be the episode's).
    const start = paths.length > 0 && paths[0].cells.length > 0 ? paths[0].cells[0] : g.start;
    if (start) {
      const [x, y] = start;
      el('rect', { x: X(x) + 1, y: Y(y) + 1, width: size - 2, height: size - 2, fill: 'none', stroke: '#222', 'stroke-width': 2 }, svg);
      const s = el('text', { x: X(x) + 3, y: Y(y) + size * 0.35, 'font-size': size * 0.32, 'font-weight': 700, fill: '#222', class: 'start' }, svg);
      s.textContent = 'S';
    }
    paths.forEach((p, j) => {
      // Overlaid paths are shifted apart, all within their cells.
      const off = paths.length > 1 ? (j - (paths.length - 1) / 2) * size * Math.min(0.16, 0.6 / paths.length) : 0;
      const centre = ([x, y]) => [X(x) + size / 2 + off, Y(y) + size / 2 + off];
      const points = p.cells.map(centre);
      el('polyline', { points: points.map((q) => q.join(',')).join(' '), fill: 'none', stroke: p.colour, 'stroke-width': Math.max(2, size / 9), 'stroke-linejoin': 'round', 'stroke-linecap': 'round', opacity: 0.85 }, svg);
      // Each cell entered is labelled with every step that enters it, in order.
      const labels = new Map();
      p.cells.forEach((c, i) => {
        if (i === 0) return;
        const key = c.join(',');
        if (!labels.has(key)) labels.set(key, { at: points[i], steps: [] });
        labels.get(key).steps.push(i);
      });
      const r = Math.max(5, size * 0.2);
      for (const { at: [cx, cy], steps } of labels.values()) {
        const text = steps.join(',');
        const w = Math.max(2 * r, r * 0.75 * text.length + r * 0.6);
        el('rect', { x: cx - w / 2, y: cy - r, width: w, height: 2 * r, rx: r, fill: '#fff', stroke: p.colour, 'stroke-width': 2 }, svg);
        const t = el('text', { x: cx, y: cy + r * 0.38, 'font-size': r * 1.1, 'text-anchor': 'middle', fill: p.colour, 'font-weight': 700, class: 'step' }, svg);
        t.textContent = text;
      }
    });
    return svg;
  }

  function statesText(path) {
    const cut = path.cut > 0 ? ` … (${path.cut} more)` : '';
    return `states ${path.states.join(' → ')}${cut}`;
  }

  function optionName(kind, j) {
    return `${kind === 'policy' ? 'Plan' : 'Path'} ${j + 1}`;
  }

  function renderOptions(q) {
    const box = $('options');
    box.replaceChildren();
    const buttons = $('option-buttons');
    buttons.replaceChildren();
    const layout = document.querySelector('input[name=layout]:checked').value;
    const grid = domain.grid !== null;
    const across = layout === 'side' ? q.options.length : 1;
    const width = Math.max(200, Math.min(420, ((box.clientWidth || 800) - 16 * (across - 1)) / across - 44));
    if (grid && layout === 'overlay') {
      const fig = html('div', { class: 'option', id: 'option-all' }, null, box);
      html('h4', {}, 'All options, overlaid', fig);
      const paths = q.options.map((o, j) => ({ cells: o.cells, colour: OPTION_COLOURS[j % OPTION_COLOURS.length] }));
      fig.appendChild(drawGrid(paths, Math.min(560, (box.clientWidth || 800) - 30), 'all options'));
    }
    q.options.forEach((o, j) => {
      const colour = OPTION_COLOURS[j % OPTION_COLOURS.length];
      const name = optionName(q.kind, j);
      if (!grid || layout === 'side') {
        const fig = html('div', { class: 'option', id: `option-${j + 1}`, style: `border-color: ${colour}` }, null, box);
        html('h4', { style: `color: ${colour}` }, name, fig);
        if (grid) fig.appendChild(drawGrid([{ cells: o.cells, colour }], width, name));
        if (grid && o.cut > 0) html('div', { class: 'moves' }, `(${o.cut} more states not drawn)`, fig);
        else html('div', { class: 'states' }, statesText(o), fig);
        if (o.moves.length > 0) html('div', { class: 'moves' }, `moves: ${o.moves.join(', ')}`, fig);
      }
      const b = html('button', { type: 'button', class: 'answer', id: `answer-${j + 1}`, style: `border-color: ${colour}; color: ${colour}`, title: `key ${j + 1}` }, `I prefer ${name.toLowerCase()}`, buttons);
      b.addEventListener('click', () => answer(j + 1));
    });
    renderRanking(q);
  }

  // A ranking is built by clicking the options from best to worst; the last one is implied,
  // and the order is sent as soon as it is whole. It belongs to one round.
  let ranked = { round: 0, order: [] };

  function renderRanking(q) {
    $('ranking').hidden = !q.ranking;
    if (!q.ranking) return;
    if (ranked.round !== q.round) ranked = { round: q.round, order: [] };
    const order = ranked.order;
    // (`ranked.order` is replaced when an order is sent; read it afresh on every render.)
    const names = (list) => list.map((j) => optionName(q.kind, j - 1).toLowerCase()).join(', ');
    $('rank-line').textContent = order.length === 0
      ? `Or rank all ${q.options.length}, best first (it tells the robot more): click them in order.`
      : `Your order so far, best first: ${names(order)}. Next:`;
    const row = $('rank-buttons');
    row.replaceChildren();
    q.options.forEach((o, j) => {
      if (order.includes(j + 1)) return;
      const colour = OPTION_COLOURS[j % OPTION_COLOURS.length];
      const b = html('button', { type: 'button', class: 'rank', id: `rank-${j + 1}`, style: `border-color: ${colour}; color: ${colour}` }, optionName(q.kind, j), row);
      b.addEventListener('click', () => {
        if (order.includes(j + 1)) return;
        order.push(j + 1);
        if (order.length === q.options.length - 1) {
          const last = q.options.map((_, i) => i + 1).find((i) => !order.includes(i));
          const whole = [...order, last];
          // Sent, the order starts again: a ranking not counted, or refused, is ranked anew.
          ranked.order = [];
          renderRanking(q);
          answer(whole);
        } else renderRanking(q);
      });
    });
    const clear = $('rank-clear');
    clear.dataset.off = order.length > 0 ? '0' : '1';
    clear.disabled = document.body.dataset.state === 'busy' || order.length === 0;
  }

  // The candidates a table lists: every one (with weight, when `weighted`), or past
  // BELIEF_ROWS candidates the BELIEF_LISTED most likely, and how many with weight are left out.
  function listedCandidates(weighted) {
    const all = domain.candidates.map((_, r) => r);
    if (all.length <= BELIEF_ROWS) return { rows: weighted ? all.filter((r) => state.belief[r] > 0) : all, more: 0 };
    const withWeight = all.filter((r) => state.belief[r] > 0);
    withWeight.sort((a, b) => state.belief[b] - state.belief[a] || a - b);
    const rows = withWeight.slice(0, BELIEF_LISTED);
    return { rows, more: withWeight.length - rows.length };
  }

  function renderValues(q) {
    const table = $('values-table');
    table.replaceChildren();
    const head = html('tr', {}, null, table);
    html('th', {}, 'candidate', head);
    html('th', {}, 'weight', head);
    q.options.forEach((_, j) => html('th', {}, optionName(q.kind, j), head));
    const listed = listedCandidates(true);
    listed.rows.forEach((r) => {
      const row = html('tr', {}, null, table);
      html('td', {}, domain.candidates[r], row);
      html('td', {}, state.belief[r].toFixed(3), row);
      q.scores[r].forEach((v) => html('td', {}, v.toFixed(4), row));
    });
    const what = q.kind === 'policy' ? "the plan's value under the candidate reward" : "minus the expected distance from the candidate's own path";
    const more = listed.more > 0 ? ` The ${listed.rows.length} most likely candidates; ${listed.more} more have weight.` : '';
    html('caption', {}, `Higher is better (${what}).${more}`, table);
  }

  function renderBelief() {
    const box = $('belief');
    box.replaceChildren();
    const n = domain.candidates.length;
    const order = domain.candidates.map((_, r) => r);
    if (n > BELIEF_ROWS) {
      // Every candidate as a column, in the file's order, scaled to the largest weight (up to
      // BELIEF_COLUMNS of them; past that, the summary and the most likely alone).
      const top = state.belief.reduce((m, p) => Math.max(m, p), 0) || 1;
      const w = n > BELIEF_COLUMNS ? 0 : 280;
      const h = 70;
      if (w > 0) {
        const svg = el('svg', { width: w, height: h, viewBox: `0 0 ${w} ${h}`, role: 'img', 'aria-label': 'the belief over every candidate', id: 'belief-columns' }, box);
        const step = w / n;
        state.belief.forEach((p, r) => {
          const bh = (h - 2) * (p / top);
          el('rect', { x: r * step, y: h - 1 - bh, width: Math.max(0.6, step * 0.8), height: bh, fill: '#4a7bb7' }, svg);
        });
        el('line', { x1: 0, y1: h - 0.5, x2: w, y2: h - 0.5, stroke: '#999' }, svg);
      }
      order.sort((a, b) => state.belief[b] - state.belief[a] || a - b);
      const s = state.belief_summary;
      const what = w > 0 ? `Each column is one of the ${n} candidates; ${s.support}` : `Of the ${n} candidates, ${s.support}`;
      html('p', { class: 'quiet', id: 'belief-summary' }, `${what} ${s.support === 1 ? 'has' : 'have'} weight (effective sample size ${s.effective_size.toFixed(1)}, entropy ${s.entropy.toFixed(3)} nats). The most likely:`, box);
    }
    order.slice(0, n > BELIEF_ROWS ? BELIEF_LISTED : n).forEach((r) => {
      const p = state.belief[r];
      const row = html('div', { class: 'bar-row', 'data-candidate': String(r), 'data-p': String(p) }, null, box);
      html('span', { class: 'name', title: domain.candidates[r] }, domain.candidates[r], row);
      const bar = html('span', { class: 'bar' }, null, row);
      html('span', { style: `width: ${(100 * p).toFixed(2)}%` }, null, bar);
      html('span', { class: 'p' }, p.toFixed(3), row);
    });
  }

  function renderLegend(kind) {
    const box = $('legend');
    box.replaceChildren();
    const row = (swatch, text) => {
      const r = html('div', { class: 'legend-row' }, null, box);
      const s = html('span', { class: 'swatch' }, null, r);
      Object.assign(s.style, swatch);
      html('span', {}, text, r);
    };
    if (!domain.grid) {
      html('p', { class: 'quiet' }, domain.grid_note, box);
    } else {
      const paths = state && state.status === 'asking' && kind === 'trajectory';
      row({ border: '2px solid #222' }, paths ? 'S: where the paths start' : 'S: the start');
      row({ background: 'repeating-linear-gradient(45deg, #fff 0 3px, #999 3px 5px)' }, 'the episode ends there');
      const mode = document.querySelector('input[name=shade]:checked').value;
      if (mode === 'features' || domain.grid.rewards.length === 0) {
        domain.grid.features.forEach((f, i) => row({ background: FEATURE_COLOURS[i % FEATURE_COLOURS.length] }, f.name));
      } else {
        row({ background: 'rgb(40,160,70)' }, 'rewarded (darker: more)');
        row({ background: 'rgb(210,50,40)' }, 'penalised (darker: more)');
      }
      html('p', { class: 'quiet' }, 'Numbers: the steps in order; a cell entered twice shows both steps.', box);
      if (kind === 'policy') html('p', { class: 'quiet' }, 'Each plan is drawn along its most likely path from S.', box);
    }
  }

  function renderPlan() {
    const plan = state.plan;
    const box = $('plan');
    box.replaceChildren();
    if (!plan) return;
    if (domain.grid) {
      box.appendChild(drawGrid([{ cells: plan.path.cells, colour: '#222' }], 420, 'final plan'));
      if (plan.path.cut > 0) html('p', { class: 'quiet' }, `(${plan.path.cut} more states not drawn)`, box);
    }
    else html('p', { class: 'states' }, statesText(plan.path), box);
    if (plan.note) html('p', { class: 'quiet', id: 'plan-note' }, plan.note, box);
    const table = $('plan-values');
    table.replaceChildren();
    const head = html('tr', {}, null, table);
    html('th', {}, 'candidate', head);
    html('th', {}, 'belief', head);
    html('th', {}, 'value of the plan', head);
    const listed = listedCandidates(false);
    listed.rows.forEach((r) => {
      const tr = html('tr', {}, null, table);
      html('td', {}, domain.candidates[r], tr);
      html('td', {}, state.belief[r].toFixed(3), tr);
      html('td', {}, plan.values[r].toFixed(4), tr);
    });
    if (listed.more > 0) html('caption', {}, `The ${listed.rows.length} most likely candidates; ${listed.more} more have weight.`, table);
  }

  function answerText(a, kind) {
    if (Array.isArray(a)) return `ranked ${a.map((j) => optionName(kind, j - 1).toLowerCase()).join(' > ')}`;
    return a === '=' ? 'about equal' : optionName(kind, a - 1).toLowerCase();
  }

  function render() {
    const q = state.question;
    const asking = state.status === 'asking' && q !== null;
    document.body.dataset.round = asking ? String(q.round) : 'done';
    document.body.dataset.answered = String(state.answered);
    $('asking').hidden = !asking;
    $('done').hidden = asking;
    $('notice').textContent = state.notice || '';
    const kind = q ? q.kind : 'policy';
    if (asking) {
      $('round-line').textContent = `Question ${q.round} of at most ${state.max_rounds}`;
      $('question-text').textContent = q.text;
      $('question-effect').textContent = q.effect;
      const notes = $('notes');
      notes.replaceChildren();
      for (const n of [q.fewer_note, ...q.notes]) if (n) html('p', {}, n, notes);
      renderOptions(q);
      renderValues(q);
      const eq = $('about-equal');
      eq.dataset.off = q.about_equal ? '0' : '1';
      eq.title = q.about_equal ? 'The options are about equal to you (key =)' : '"About equal" is off for this session';
      $('evoi-line').dataset.evoi = String(q.evoi);
      $('evoi-line').textContent = q.worth;
    } else {
      $('stopped').textContent = state.stopped ? `Stopped: ${state.stopped}.` : 'No question is open.';
      $('evoi-line').textContent = '';
      renderPlan();
    }
    $('undo').dataset.off = state.can_undo ? '0' : '1';
    $('finish').dataset.off = asking ? '0' : '1';
    renderBelief();
    const history = $('history');
    history.replaceChildren();
    for (const h of state.history) html('li', {}, `Round ${h.round}: ${answerText(h.answer, h.kind)}`, history);
    $('download').href = `${sessionPath()}/transcript?token=${encodeURIComponent(token)}`;
    renderLegend(kind);
  }

  function redraw() {
    if (state) render();
  }

  async function start() {
    if (!token) {
      showError('This address has no token: open the address that `evoi serve` printed, token included.');
      $('subtitle').textContent = '';
      return;
    }
    setBusy(true, 'Choosing the first question…');
    try {
      domain = await api('GET', '/api/domain');
      $('title').textContent = domain.name ? `evoi: ${domain.name}` : 'evoi';
      $('subtitle').textContent = `${domain.candidates.length} candidate rewards; ${domain.method} questions of up to ${domain.k} options.`;
      const select = $('shade-candidate');
      html('option', { value: '-1' }, 'expected, under the belief', select);
      domain.candidates.forEach((name, r) => html('option', { value: String(r) }, name, select));
      $('shading').hidden = !domain.grid;
      $('layout').hidden = !domain.grid;
      if (domain.grid && domain.grid.rewards.length === 0) {
        document.querySelector('input[name=shade][value=rewards]').disabled = true;
        select.disabled = true;
      }
      // A session named in the address (?session=ID), else this tab's last one, else a new one.
      const named = new URLSearchParams(location.search).get('session');
      const saved = [named, sessionStorage.getItem(`evoi-session-${token}`)].find((id) => id && /^[0-9a-f]{16}$/.test(id));
      state = null;
      if (saved) {
        try {
          state = await api('GET', `/api/sessions/${saved}`);
        } catch (e) {
          state = null;
        }
      }
      if (!state) state = await api('POST', '/api/sessions');
      sessionStorage.setItem(`evoi-session-${token}`, state.session);
      render();
    } catch (e) {
      showError(e.message);
    } finally {
      setBusy(false);
    }
  }

  $('about-equal').addEventListener('click', () => answer('='));
  $('rank-clear').addEventListener('click', () => {
    ranked.order = [];
    if (state && state.question) renderRanking(state.question);
  });
  $('undo').addEventListener('click', () => state && act('POST', `${sessionPath()}/undo`, undefined, 'Taking back the last action…'));
  $('finish').addEventListener('click', () => state && act('POST', `${sessionPath()}/finish`, undefined, 'Finding the plan…'));
  $('again').addEventListener('click', () => state && busyWith('Choosing the first question…', async () => {
    // The finished session is closed, so that it holds no room on the server.
    await api('DELETE', sessionPath()).catch(() => null);
    const fresh = await api('POST', '/api/sessions');
    try {
      sessionStorage.setItem(`evoi-session-${token}`, fresh.session);
    } catch (e) {
      // Without storage a reload starts yet another session; this one is shown all the same.
    }
    return fresh;
  }));
  for (const input of document.querySelectorAll('input[name=shade], input[name=layout]')) input.addEventListener('change', redraw);
  $('shade-candidate').addEventListener('change', () => {
    document.querySelector('input[name=shade][value=rewards]').checked = true;
    redraw();
  });
  document.addEventListener('keydown', (event) => {
    if (!state || document.body.dataset.state === 'busy' || event.target.tagName === 'SELECT') return;
    if (event.repeat || event.ctrlKey || event.metaKey || event.altKey) return;
    const q = state.question;
    if (state.status === 'asking' && q) {
      const j = Number(event.key);
      if (Number.isInteger(j) && j >= 1 && j <= q.options.length) answer(j);
      else if (event.key === '=' && q.about_equal) answer('=');
    }
    if (event.key === 'u' && state.can_undo) $('undo').click();
  });
  start();
})();
