// The start screen: the scores (GET /api/scores) with a button to open a room on each
// (POST /api/rooms), joining a room by id, and submitting a score (POST /api/scores) in an
// editor with line numbers that marks a rejected score's errors at their lines and columns.

const $ = (id) => document.getElementById(id);
let wired = false;
let ctx = null;

export function initStart(context) {
  ctx = context;
  if (!wired) {
    wired = true;
    wire();
  }
  loadScores();
  renderGutter();
}

async function loadScores(highlight) {
  const list = $('score-list');
  try {
    const r = await fetch('/api/scores');
    if (!r.ok) throw new Error(`${r.status}`);
    const { scores } = await r.json();
    if (!scores.length) {
      list.replaceChildren(li('muted', 'No scores yet: add one on the right.'));
      return;
    }
    list.replaceChildren(...scores.map((s) => scoreItem(s, s.id === highlight)));
  } catch (e) {
    list.replaceChildren(li('error', `The service does not answer (${e.message}).`));
  }
}

function li(cls, text) {
  const e = document.createElement('li');
  e.className = cls;
  e.textContent = text;
  return e;
}

function scoreItem(s, fresh) {
  const e = document.createElement('li');
  e.className = `score-item${fresh ? ' is-new' : ''}`;
  e.dataset.scoreId = s.id;
  const info = document.createElement('div');
  info.className = 'score-info';
  const t = document.createElement('div');
  t.className = 'score-name';
  t.textContent = s.title;
  const m = document.createElement('div');
  m.className = 'muted small';
  const dancers = (s.dancers || []).map((d) => d.name).join(', ');
  m.textContent = `${s.bars} bar${s.bars === 1 ? '' : 's'} · ${Math.round(s.duration)} s${dancers ? ` · ${dancers}` : ''}`;
  info.append(t, m);
  const b = document.createElement('button');
  b.className = 'btn primary';
  b.textContent = 'Rehearse';
  b.setAttribute('aria-label', `Open a room for ${s.title}`);
  b.addEventListener('click', () => createRoom(s.id, b));
  e.append(info, b);
  return e;
}

async function createRoom(scoreId, button) {
  button.disabled = true;
  status('Opening a room…');
  try {
    const r = await fetch('/api/rooms', {
      method: 'POST',
      headers: { 'content-type': 'application/json', ...ctx.authHeaders() },
      body: JSON.stringify({ score_id: scoreId }),
    });
    const body = await r.json().catch(() => ({}));
    if (r.status !== 201) throw new Error(body.detail || `the service answered ${r.status}`);
    status('');
    ctx.openRoom(body.id, 'conductor');
  } catch (e) {
    status(`Could not open a room: ${e.message}`, true);
  } finally {
    button.disabled = false;
  }
}

function status(text, bad = false) {
  const s = $('start-status');
  s.textContent = text;
  s.classList.toggle('error', bad);
}

// ---- the editor --------------------------------------------------------------------------

let errors = [];

function lineCount() {
  return $('editor-text').value.split('\n').length;
}

function renderGutter() {
  const g = $('editor-gutter');
  const n = lineCount();
  const bad = new Map();
  for (const e of errors) if (!bad.has(e.line)) bad.set(e.line, e);
  const parts = [];
  for (let i = 1; i <= n; i++) {
    const d = document.createElement('div');
    d.className = bad.has(i) ? 'ln error' : 'ln';
    d.dataset.line = String(i);
    d.textContent = String(i);
    if (bad.has(i)) d.title = bad.get(i).message;
    parts.push(d);
  }
  g.replaceChildren(...parts);
  const marks = $('editor-marks');
  const lh = lineHeight();
  const cw = charWidth();
  marks.replaceChildren(...errors.flatMap((e) => {
    const band = document.createElement('div');
    band.className = 'mark-line';
    band.dataset.line = String(e.line);
    band.style.top = `${(e.line - 1) * lh + 8}px`;
    band.style.height = `${lh}px`;
    const caret = document.createElement('div');
    caret.className = 'mark-col';
    caret.style.top = `${(e.line - 1) * lh + 8}px`;
    caret.style.height = `${lh}px`;
    caret.style.left = `${(e.column - 1) * cw + 10}px`;
    return [band, caret];
  }));
  syncScroll();
}

let measured = null;
function measure() {
  if (measured) return measured;
  const ta = $('editor-text');
  const probe = document.createElement('span');
  const cs = getComputedStyle(ta);
  probe.style.cssText = `position:absolute;visibility:hidden;white-space:pre;font:${cs.font};`;
  probe.textContent = 'x'.repeat(40);
  document.body.append(probe);
  const w = probe.getBoundingClientRect().width / 40;
  probe.remove();
  measured = { cw: w || 8, lh: parseFloat(cs.lineHeight) || 20 };
  return measured;
}
const lineHeight = () => measure().lh;
const charWidth = () => measure().cw;

function syncScroll() {
  const ta = $('editor-text');
  $('editor-gutter').scrollTop = ta.scrollTop;
  $('editor-marks').style.transform = `translate(${-ta.scrollLeft}px, ${-ta.scrollTop}px)`;
}

function showErrors(list) {
  errors = list;
  renderGutter();
  const ol = $('editor-errors');
  ol.replaceChildren(...list.map((e) => {
    const item = document.createElement('li');
    item.dataset.line = String(e.line);
    item.dataset.column = String(e.column);
    const b = document.createElement('button');
    b.className = 'error-item';
    const where = document.createElement('span');
    where.className = 'where';
    where.textContent = `Line ${e.line}, col ${e.column}`;
    const msg = document.createElement('span');
    msg.className = 'msg';
    msg.textContent = e.message;
    b.append(where, msg);
    b.addEventListener('click', () => jumpTo(e.line, e.column));
    item.append(b);
    return item;
  }));
}

function jumpTo(line, column) {
  const ta = $('editor-text');
  const lines = ta.value.split('\n');
  let pos = 0;
  for (let i = 0; i < line - 1 && i < lines.length; i++) pos += lines[i].length + 1;
  // columns count code points
  const chars = Array.from(lines[line - 1] || '');
  pos += chars.slice(0, column - 1).join('').length;
  ta.focus();
  ta.setSelectionRange(pos, pos);
  ta.scrollTop = Math.max(0, (line - 4) * lineHeight());
  syncScroll();
}

async function submit() {
  const text = $('editor-text').value;
  const btn = $('editor-submit');
  btn.disabled = true;
  try {
    const r = await fetch('/api/scores', {
      method: 'POST',
      headers: { 'content-type': 'text/plain; charset=utf-8', ...ctx.authHeaders() },
      body: text,
    });
    const body = await r.json().catch(() => ({}));
    if (r.status === 201) {
      showErrors([]);
      $('editor').classList.remove('has-errors');
      ctx.toast(`Added “${body.title}”`);
      status(`Added “${body.title}”. Open a room on it from the list.`);
      loadScores(body.id);
    } else if (r.status === 422 && Array.isArray(body.errors)) {
      $('editor').classList.add('has-errors');
      showErrors(body.errors);
      status(`${body.errors.length} error${body.errors.length === 1 ? '' : 's'}: nothing was stored.`, true);
      if (body.errors[0]) jumpTo(body.errors[0].line, body.errors[0].column);
    } else {
      status(body.detail || `The service answered ${r.status}.`, true);
    }
  } catch (e) {
    status(`The service does not answer (${e.message}).`, true);
  } finally {
    btn.disabled = false;
  }
}

function wire() {
  const ta = $('editor-text');
  ta.addEventListener('scroll', syncScroll);
  ta.addEventListener('input', () => {
    if (errors.length) {
      // the marks stay until the next check, but follow the line count
      errors = errors.filter((e) => e.line <= lineCount());
    }
    renderGutter();
  });
  ta.addEventListener('keydown', (e) => {
    if (e.key === 'Tab') {
      e.preventDefault();
      ta.setRangeText('  ', ta.selectionStart, ta.selectionEnd, 'end');
      renderGutter();
    }
    if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) submit();
  });
  $('editor-submit').addEventListener('click', submit);
  $('editor-file').addEventListener('change', async (e) => {
    const f = e.target.files[0];
    if (!f) return;
    ta.value = await f.text();
    showErrors([]);
    status(`Opened ${f.name}. Press “Check & add”.`);
  });
  const join = (role) => {
    const id = $('join-id').value.trim();
    if (!id) return $('join-id').focus();
    ctx.openRoom(id, role);
  };
  $('join-form').addEventListener('submit', (e) => {
    e.preventDefault();
    join('viewer');
  });
  $('join-conduct').addEventListener('click', () => join('conductor'));
}
