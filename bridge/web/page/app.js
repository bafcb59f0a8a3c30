// lauv-hil live view: one WebSocket (/ws, see PROTOCOL.md), plain DOM, Chart.js 3 (global Chart).
'use strict';
(() => {
  const DRAW_MS = 250;        // charts redraw at most 4 times a second
  const RETRY_MS = 2000;
  const EVENTS_KEPT = 200;
  const TRACK_STEP_S = 1.0;   // plan-view track: one point per virtual second...
  const TRACK_KEPT = 3600;    // ...for the last hour
  const C = {
    truth: '#4ea1ff', reported: '#f5a524', set: '#9aa7b8', pitch: '#4ea1ff', roll: '#3ddc97',
    track: '#4ea1ff', beacon: '#f5a524', me: '#ffffff', bar: '#4ea1ff',
    fins: ['#4ea1ff', '#f5a524', '#3ddc97', '#e66bd1', '#ff6b6b', '#b3a1ff', '#ffd166', '#7bdff2'],
  };

  // ---- small helpers (every field may be missing: older/newer servers) ----
  const $ = (id) => document.getElementById(id);
  const obj = (v) => (v && typeof v === 'object' && !Array.isArray(v) ? v : {});
  const arr = (v) => (Array.isArray(v) ? v : []);
  const num = (v) => (typeof v === 'number' && Number.isFinite(v) ? v : NaN);
  const fix = (v, d) => (Number.isFinite(num(v)) ? v.toFixed(d) : '—');
  const str = (v) => (v === undefined || v === null ? '' : typeof v === 'object' ? JSON.stringify(v) : String(v));
  const setText = (el, t) => { if (el && el.textContent !== t) el.textContent = t; };
  const wrap360 = (d) => (Number.isFinite(d) ? ((d % 360) + 360) % 360 : NaN);
  function fmtDur(s) {
    s = num(s);
    if (!Number.isFinite(s)) return '—';
    const a = Math.abs(s);
    if (a < 1e-3) return (s * 1e6).toFixed(0) + ' µs';
    if (a < 1) return (s * 1e3).toFixed(2) + ' ms';
    return s.toFixed(2) + ' s';
  }
  const pct = (v) => (Number.isFinite(num(v)) ? (v * 100).toFixed(1) + ' %' : '—');
  const ms = (v) => (Number.isFinite(num(v)) ? (v * 1e3).toFixed(3) : '—');

  const S = {
    ws: null, retry: null, hello: null, history: 60, speedup: 1, vehicles: [], world: false,
    nextId: 1, pending: new Map(), updates: 0, lastDraw: 0, drawQueued: false, jsonEdited: false,
  };

  // ---- connection ----
  function setConn(state) {
    const el = $('connection');
    setText(el, state);
    el.className = 'conn conn-' + state;
  }

  function connect() {
    S.retry = null;
    setConn('connecting');
    let ws;
    try {
      // The run's token, put in the page by the server (never a cookie: those go to every port of the host).
      const token = (document.querySelector('meta[name="lauv-hil-token"]') || {}).content || '';
      ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws?token=' + encodeURIComponent(token));
    } catch (e) { scheduleRetry(); return; }
    S.ws = ws;
    ws.onopen = () => setConn('connected');
    ws.onmessage = (ev) => {
      let m;
      try { m = JSON.parse(ev.data); } catch (e) { return; }  // not ours: ignore
      try { onMessage(obj(m)); } catch (e) { console.error('live view: message not shown:', e); }
    };
    ws.onclose = () => {
      if (S.ws !== ws) return;
      S.ws = null;
      setConn('disconnected');
      for (const p of S.pending.values()) if (p) showError(p.cmd + ': connection closed before the reply');
      S.pending.clear();
      scheduleRetry();
    };
  }
  function scheduleRetry() { if (!S.retry) S.retry = setTimeout(connect, RETRY_MS); }

  function onMessage(m) {
    if (m.type === 'hello') onHello(m);
    else if (m.type === 'update') onUpdate(m);
    else if (m.type === 'reply') onReply(obj(m.reply));
  }

  // ---- requests and replies ----
  function send(cmd, args) {
    if (!S.ws || S.ws.readyState !== WebSocket.OPEN) { showError(cmd + ': not connected'); return; }
    const id = S.nextId++;
    S.pending.set(id, { cmd });
    S.ws.send(JSON.stringify({ cmd, args: args || {}, id }));
    // Both stay empty until the reply: a non-empty one means the server has answered.
    setText($('action-result'), '');
    setText($('action-error'), '');
  }
  function showError(text) { setText($('action-error'), text); if (text) setText($('action-result'), ''); }

  function onReply(r) {
    const p = S.pending.get(r.id);
    S.pending.delete(r.id);
    const cmd = p ? p.cmd : '';
    if (r.ok !== true) { showError(str(r.error) || 'request refused'); return; }
    showError('');
    const res = obj(r.result);
    let text = (cmd || 'request') + ' ok';
    if (cmd === 'pause' || cmd === 'resume') text = res.paused === false ? 'resumed' : res.paused === true ? 'paused' : cmd + 'd';
    else if (cmd === 'add-fault') text = 'added fault ids ' + (arr(res.ids).join(', ') || '—') + (res.vehicle ? ' on ' + res.vehicle : '');
    else if (cmd === 'clear-fault') text = 'cleared ' + str(res.cleared);
    setText($('action-result'), text);
  }

  // A command about one vehicle names it in a world (the server needs it there).
  function withVehicle(args, name) {
    if (S.world && name) args.vehicle = name;
    return args;
  }

  // ---- hello: (re)build everything ----
  function onHello(h) {
    S.hello = h;
    S.history = num(h.history_s) > 0 ? h.history_s : 60;
    for (const v of S.vehicles) for (const c of Object.values(v.charts)) c.destroy();
    S.vehicles = [];
    const run = obj(h.run);
    const hv = arr(h.vehicles);
    S.world = hv.length > 1 || !!run.world;
    document.querySelectorAll('.world-only').forEach((e) => { e.hidden = !S.world; });
    S.speedup = num(run.speedup);
    setMode(run.mode);
    setText($('run-folder'), str(run.run_folder) || '—');

    const main = $('vehicles');
    main.replaceChildren();
    hv.forEach((hvx, i) => {
      const v = makeVehicle(obj(hvx), i);
      S.vehicles.push(v);
      main.appendChild(v.root);
      ingest(v, arr(hvx && hvx.samples));
      renderReadout(v);
    });
    fillSelect($('vehicle'), S.vehicles.map((v) => v.name || '(vehicle)'));
    fillSelect($('scenario'), arr(h.scenarios).map((s) => str(obj(s).name)));
    fillSelect($('fault-kind'), arr(h.fault_kinds).map(str));
    if (!S.jsonEdited && arr(h.scenarios).length) prefillFromScenario();
    queueDraw();
  }

  function setMode(mode) {
    if (mode === undefined) return;
    setText($('mode'), str(mode) + (S.speedup > 0 && S.speedup !== 1 ? ' ×' + S.speedup : ''));
  }

  function fillSelect(sel, names) {
    const keep = sel.value;
    sel.replaceChildren(...names.map((n, i) => { const o = document.createElement('option'); o.value = String(i); o.textContent = n; return o; }));
    if (keep && Number(keep) < names.length) sel.value = keep;
  }

  function makeVehicle(hv, index) {
    const name = str(hv.name);
    const suffix = index > 0 && name ? '-' + name : '';
    const root = $('vehicle-template').content.firstElementChild.cloneNode(true);
    const dom = {};
    root.querySelectorAll('[id]').forEach((e) => { dom[e.id] = e; e.id += suffix; });
    root.querySelectorAll('[data-ref]').forEach((e) => { dom[e.dataset.ref] = e; });
    root.dataset.vehicle = name;
    setText(dom.title, name || 'vehicle');
    const fins = Math.max(0, Math.min(8, num(hv.fins) || 4));
    const v = { name, index, dom, root, fins, beacons: arr(hv.beacons).map(obj), ring: [], track: [],
      last: null, status: {}, bus: null, canSel: null, charts: {}, dirty: true };
    makeCharts(v);
    // Row clicks and clear buttons are delegated: rows are updated in place, never rebuilt.
    dom['can-ids'].addEventListener('click', (e) => {
      const tr = e.target.closest('tr.can-id');
      if (tr) { v.canSel = tr.dataset.id; v.dirty = true; renderBus(v); queueDraw(); }
    });
    dom.faults.addEventListener('click', (e) => {
      const b = e.target.closest('button.clear');
      if (!b) return;
      const raw = b.closest('tr').dataset.id, n = Number(raw);
      send('clear-fault', withVehicle({ id: Number.isInteger(n) ? n : raw }, name));
    });
    return v;
  }

  // ---- samples ----
  function ingest(v, samples) {
    for (const s0 of samples) {
      const s = obj(s0), t = num(s.t);
      if (!Number.isFinite(t)) continue;
      // The hello and the next update may both hold a sample: keep time going forward.
      if (v.last && t <= num(v.last.t)) continue;
      v.ring.push(s);
      v.last = s;
      const n = num(s.north_m), e = num(s.east_m);
      const lt = v.track.length ? v.track[v.track.length - 1].t : -Infinity;
      if (Number.isFinite(n) && Number.isFinite(e) && (t - lt >= TRACK_STEP_S || t < lt)) {
        v.track.push({ t, x: e, y: n });
        if (v.track.length > TRACK_KEPT) v.track.splice(0, v.track.length - TRACK_KEPT);
      }
    }
    if (!v.ring.length) return;
    const cutoff = v.ring[v.ring.length - 1].t - S.history;
    let i = 0;
    while (i < v.ring.length && !(v.ring[i].t >= cutoff)) i++;
    const cap = Math.ceil(S.history * 20) + 100;  // hard bound even if samples come faster than 10 Hz
    i = Math.max(i, v.ring.length - cap);
    if (i > 0) v.ring.splice(0, i);
  }

  // ---- update ----
  function onUpdate(u) {
    if (!S.hello) return;
    const run = obj(u.run), lat = obj(run.step_lateness), web = obj(run.web);
    setMode(run.mode);
    setText($('t-sim'), fix(run.t_sim_s, 2));
    setText($('rtf'), fix(run.real_time_factor, 2));
    const paused = run.paused === true;
    setText($('paused'), run.paused === undefined ? '—' : paused ? 'paused' : 'running');
    $('paused').className = paused ? 'state-paused' : 'state-running';
    $('pause').classList.toggle('active', !paused);
    $('resume').classList.toggle('active', paused);
    setText($('lateness-p50'), fmtDur(lat.p50_s));
    setText($('lateness-p99'), fmtDur(lat.p99_s));
    setText($('lateness-max'), fmtDur(lat.max_s));
    setText($('dropped'), str(u.dropped ?? 0));
    $('dropped').classList.toggle('warn', num(u.dropped) > 0);
    setText($('seq'), str(u.seq));
    setText($('web-clients'), web.clients === undefined ? '—' : str(web.clients));
    const world = obj(u.world);
    setText($('world-contacts'), str(world.contacts_started ?? '—'));
    setText($('world-pings'), str(world.pings_between_vehicles ?? '—'));

    arr(u.vehicles).forEach((uv0, i) => {
      const uv = obj(uv0);
      // By name; by position only when the server sent no name.
      const v = typeof uv.name === 'string' ? S.vehicles.find((x) => x.name === uv.name) : S.vehicles[i];
      if (!v) return;
      ingest(v, arr(uv.samples));
      if ('status' in uv) v.status = obj(uv.status);
      renderReadout(v);
      // A list the server did not send leaves its table as it was.
      if (Array.isArray(uv.devices)) renderDevices(v, uv.devices);
      if (Array.isArray(uv.links)) renderLinks(v, uv.links);
      if (Array.isArray(uv.faults)) renderFaults(v, uv.faults);
      renderEvents(v, arr(uv.events));
      if ('bus' in uv) { v.bus = uv.bus && typeof uv.bus === 'object' ? uv.bus : null; renderBus(v); }
      v.dirty = true;
    });
    S.updates++;
    document.body.dataset.updates = String(S.updates);
    if (S.updates === 1) drawCharts();  // first update: draw now, so data-ready means "drawn"
    else queueDraw();
    if (!document.body.dataset.ready) document.body.dataset.ready = '1';
  }

  function renderReadout(v) {
    const d = v.dom, s = v.last || {}, st = v.status;
    const pick = (k, sk) => (Number.isFinite(num(s[k])) ? s[k] : st[sk || k]);
    setText(d.depth, fix(pick('depth_m'), 2));
    setText(d['t-sim-sample'], fix(v.last ? s.t : st.t_sim_s, 2));
    setText(d.speed, fix(pick('u_m_s', 'speed_m_s'), 2));
    setText(d.heading, fix(wrap360(num(pick('heading_deg'))), 1));
    setText(d.pitch, fix(pick('pitch_deg'), 1));
    setText(d.roll, fix(pick('roll_deg'), 1));
    const rep = obj(s.reported);
    setText(d.depthReported, Number.isFinite(num(rep.depth_m)) ? 'reported ' + rep.depth_m.toFixed(2) : '');
    setText(d.headingReported, Number.isFinite(num(rep.heading_deg)) ? 'reported ' + wrap360(rep.heading_deg).toFixed(1) : '');
    setText(d.rpmNow, Number.isFinite(num(s.rpm)) ? 'rpm ' + s.rpm.toFixed(0) + ' / ' + fix(s.rpm_set, 0) : '');
    const n = pick('north_m'), e = pick('east_m');
    setText(d.position, Number.isFinite(num(n)) ? 'N ' + n.toFixed(1) + ' · E ' + fix(e, 1) + ' m' : '');
    const parts = [];
    if (st.link !== undefined) parts.push('link ' + str(st.link));
    if (st.rx_frames !== undefined) parts.push('rx ' + str(st.rx_frames) + ' · tx ' + str(st.tx_frames) + ' · bad ' + str(st.bad_frames));
    if (st.faults_active !== undefined) parts.push('faults active ' + str(st.faults_active) + ' of ' + str(st.faults_total));
    setText(d.statusLine, parts.join('   ·   '));
  }

  // ---- tables: rows keyed by data-id and updated in place (buttons and selection survive) ----
  function syncRows(table, items, key, rowClass, cells, onCreate) {
    const body = table.tBodies[0];
    const old = new Map();
    for (const tr of Array.from(body.rows)) old.set(tr.dataset.id, tr);
    items.forEach((it, i) => {
      const k = str(key(it));
      const vals = cells(it);
      let tr = old.get(k);
      if (tr) old.delete(k);
      else {
        tr = document.createElement('tr');
        tr.className = rowClass;
        tr.dataset.id = k;
        vals.forEach(() => tr.appendChild(document.createElement('td')));
        if (onCreate) onCreate(tr);
      }
      if (body.rows[i] !== tr) body.insertBefore(tr, body.rows[i] || null);
      vals.forEach((c, j) => {
        const td = tr.cells[j], cell = typeof c === 'object' && c ? c : { t: c };
        setText(td, str(cell.t));
        const cls = cell.c || '';
        if (td.className !== cls) td.className = cls;
      });
      if (onCreate) onCreate(tr, it, true);
    });
    for (const tr of old.values()) tr.remove();
  }

  // The numeric fields not already in a column, as "name value" pairs.
  const BAD = /bad|error|drop|overflow|lost|loss|refused|bus_off/;
  function counters(o, skip) {
    let bad = false;
    const parts = [];
    for (const [k, val] of Object.entries(o)) {
      if (skip.includes(k) || typeof val !== 'number') continue;
      if (BAD.test(k) && val > 0) bad = true;
      parts.push(k + ' ' + (Number.isInteger(val) ? val : val.toFixed(3)));
    }
    return { t: parts.join(' · '), c: 'counters' + (bad ? ' warn' : '') };
  }

  function renderDevices(v, list) {
    const skip = ['id', 'bus', 'state', 'health', 'link', 'name', 'node'];
    syncRows(v.dom.devices, list.map(obj), (d) => d.id, 'device', (d) => [
      { t: d.id, c: 'mono' }, d.name, d.bus, d.state,
      { t: d.health, c: 'health health-' + str(d.health).replace(/[^a-z]/g, '') }, d.link, counters(d, skip)]);
  }

  function renderLinks(v, list) {
    const skip = ['name', 'interface', 'link', 'up', 'controller_state'];
    syncRows(v.dom.links, list.map(obj), (l) => str(l.name) + ' ' + str(l.interface ?? l.link), 'link', (l) => {
      const state = l.up === undefined ? '' : l.up ? 'up' : 'down';
      return [l.name, l.interface ?? l.link,
        { t: [state, str(l.controller_state)].filter(Boolean).join(', '), c: l.up === false ? 'bad' : '' }, counters(l, skip)];
    });
  }

  function renderFaults(v, list) {
    list = list.map(obj);
    syncRows(v.dom.faults, list, (f) => f.id, 'fault', (f) => [
      { t: f.id, c: 'mono' }, f.name, f.kind, { t: f.state, c: 'fstate fstate-' + str(f.state).replace(/[^a-z]/g, '') },
      f.activations, { t: f.description, c: 'desc' }], (tr, f, update) => {
      if (!update) {
        const td = tr.appendChild(document.createElement('td')), b = td.appendChild(document.createElement('button'));
        b.type = 'button'; b.className = 'clear small'; b.textContent = 'clear';
        return;
      }
      const over = f.state === 'finished' || f.state === 'cleared';
      tr.classList.toggle('done', over);
      tr.querySelector('button.clear').disabled = over;
    });
    v.dom.faultsNone.hidden = list.length > 0;
  }

  function renderEvents(v, list) {
    if (!list.length) return;
    const ol = v.dom.events;
    const atBottom = ol.scrollTop + ol.clientHeight >= ol.scrollHeight - 4;
    for (const e0 of list) {
      const e = obj(e0), li = document.createElement('li');
      li.className = 'event';
      li.dataset.kind = str(e.kind);
      for (const [cls, t] of [['t', fix(e.t_s, 2)], ['dev', str(e.device)], ['kind', str(e.kind)], ['detail', str(e.detail)]]) {
        const sp = li.appendChild(document.createElement('span'));
        sp.className = cls; sp.textContent = t;
      }
      ol.appendChild(li);
    }
    while (ol.children.length > EVENTS_KEPT) ol.firstElementChild.remove();
    if (atBottom) ol.scrollTop = ol.scrollHeight;
  }

  function renderBus(v) {
    const d = v.dom, b = v.bus;
    d.busNone.hidden = !!b;
    d.busBody.hidden = !b;
    if (!b) { setText(d.busInterface, ''); return; }
    setText(d.busInterface, str(b.interface));
    setText(d['bus-load'], pct(b.load));
    setText(d['bus-peak'], pct(b.max_load_100ms));
    setText(d['bus-frames'], str(b.frames ?? '—'));
    const ids = arr(b.ids).map(obj);
    if (!ids.some((x) => str(x.id) === v.canSel)) v.canSel = ids.length ? str(ids[0].id) : null;
    syncRows(d['can-ids'], ids, (x) => x.id, 'can-id', (x) => [
      { t: x.id, c: 'mono' }, x.name, x.frames, ms(x.period_mean_s), ms(x.period_stddev_s)]);
    for (const tr of d['can-ids'].tBodies[0].rows) tr.classList.toggle('selected', tr.dataset.id === v.canSel);
    setText(d.jitterId, v.canSel || '—');
  }

  // ---- charts ----
  function initChartDefaults() {
    Chart.defaults.color = '#8a99ab';
    Chart.defaults.borderColor = 'rgba(138,153,171,0.15)';
    Chart.defaults.font.size = 11;
    Chart.defaults.font.family = 'system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
  }

  // Line series: [label, colour, dashed, getter(sample)].
  function lineChart(canvas, series, y, extra) {
    const datasets = series.map(([label, color, dashed]) => ({
      label, data: [], borderColor: color, backgroundColor: color, borderWidth: dashed ? 1.2 : 1.6,
      borderDash: dashed ? [5, 4] : [], pointRadius: 0, ...extra,
    }));
    const chart = new Chart(canvas, {
      type: 'line',
      data: { datasets },
      options: {
        animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
        interaction: { mode: 'nearest', axis: 'x', intersect: false },
        plugins: {
          legend: { labels: { boxWidth: 14, boxHeight: 2, padding: 8 } },
          tooltip: { callbacks: { title: (it) => (it.length ? 't ' + it[0].parsed.x.toFixed(1) + ' s' : '') } },
        },
        scales: { x: { type: 'linear', ticks: { maxTicksLimit: 7, callback: (t) => t.toFixed(0) } }, y },
      },
    });
    chart.$get = series.map((s) => s[3]);
    return chart;
  }

  // Heading crosses 360/0: a segment across the wrap is not drawn.
  const wrapSegment = { borderColor: (ctx) => (Math.abs(ctx.p1.parsed.y - ctx.p0.parsed.y) > 180 ? 'transparent' : undefined) };

  function makeCharts(v) {
    if (!window.Chart) return;  // page still works without charts
    const d = v.dom, r = (s, k) => num(obj(s.reported)[k]);
    v.charts.depth = lineChart(d['chart-depth'], [
      ['truth', C.truth, false, (s) => num(s.depth_m)], ['reported', C.reported, true, (s) => r(s, 'depth_m')]],
    { reverse: true, suggestedMin: 0, title: { display: true, text: 'm (down)' } });
    v.charts.attitude = lineChart(d['chart-attitude'], [
      ['pitch', C.pitch, false, (s) => num(s.pitch_deg)], ['roll', C.roll, false, (s) => num(s.roll_deg)],
      ['pitch rep.', C.pitch, true, (s) => r(s, 'pitch_deg')], ['roll rep.', C.roll, true, (s) => r(s, 'roll_deg')]],
    { suggestedMin: -10, suggestedMax: 10 });
    v.charts.heading = lineChart(d['chart-heading'], [
      ['truth', C.truth, false, (s) => wrap360(num(s.heading_deg))],
      ['reported', C.reported, true, (s) => wrap360(r(s, 'heading_deg'))]],
    { min: 0, max: 360, ticks: { stepSize: 90 } }, { segment: wrapSegment });
    v.charts.rpm = lineChart(d['chart-rpm'], [
      ['rpm', C.truth, false, (s) => num(s.rpm)], ['set-point', C.set, true, (s) => num(s.rpm_set)]], { suggestedMin: 0 });
    const fins = [];
    for (let i = 0; i < v.fins; i++) {
      const col = C.fins[i % C.fins.length];
      fins.push(['fin ' + (i + 1), col, false, (s) => num(arr(s.fins_deg)[i])]);
      fins.push(['fin ' + (i + 1) + ' set', col, true, (s) => num(arr(s.fins_set_deg)[i])]);
    }
    v.charts.fins = lineChart(d['chart-fins'], fins, { suggestedMin: -5, suggestedMax: 5 });
    v.charts.fins.options.plugins.legend.labels.filter = (item) => !item.text.endsWith(' set');
    v.charts.plan = planChart(d['chart-plan'], v);
    v.charts.jitter = new Chart(d['chart-jitter'], {
      type: 'bar',
      data: { labels: [], datasets: [{ label: 'periods', data: [], backgroundColor: C.bar, barPercentage: 1, categoryPercentage: 0.9 }] },
      options: {
        animation: false, responsive: true, maintainAspectRatio: false, plugins: { legend: { display: false } },
        scales: { x: { ticks: { maxRotation: 0, autoSkip: true, maxTicksLimit: 6 } }, y: { beginAtZero: true, ticks: { precision: 0 } } },
      },
    });
  }

  // Beacon ids written next to their markers (Chart.js has no data labels built in).
  const beaconLabels = {
    id: 'beaconLabels',
    afterDatasetsDraw(chart) {
      const meta = chart.getDatasetMeta(1), ctx = chart.ctx;
      if (!meta || meta.hidden) return;
      ctx.save();
      ctx.fillStyle = C.beacon;
      ctx.font = '11px system-ui, sans-serif';
      meta.data.forEach((el, i) => {
        const p = chart.data.datasets[1].data[i];
        if (p) ctx.fillText('B' + str(p.id), el.x + 8, el.y - 6);
      });
      ctx.restore();
    },
  };

  function planChart(canvas, v) {
    const beacons = v.beacons.map((b) => ({ x: num(b.east_m), y: num(b.north_m), id: b.id }))
      .filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
    return new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [
          { label: 'track', data: [], showLine: true, borderColor: C.track, borderWidth: 1.5, pointRadius: 0, pointStyle: 'line' },
          { label: 'LBL beacons', data: beacons, pointStyle: 'triangle', pointRadius: 7, backgroundColor: C.beacon, borderColor: C.beacon },
          { label: 'vehicle', data: [], pointRadius: 6, pointHoverRadius: 7, backgroundColor: C.me, borderColor: C.track, borderWidth: 2 },
        ],
      },
      options: {
        animation: false, parsing: false, responsive: true, maintainAspectRatio: false,
        plugins: {
          legend: { labels: { boxWidth: 10, padding: 8, usePointStyle: true } },
          tooltip: { callbacks: { label: (c) => (c.datasetIndex === 1 ? 'beacon ' + str(c.raw.id) + ': ' : '') +
            'N ' + c.parsed.y.toFixed(1) + ', E ' + c.parsed.x.toFixed(1) } },
        },
        scales: {
          x: { type: 'linear', title: { display: true, text: 'east (m)' }, ticks: { includeBounds: false } },
          y: { type: 'linear', title: { display: true, text: 'north (m)' }, ticks: { includeBounds: false } },
        },
      },
      plugins: [beaconLabels],
    });
  }

  function fillLine(chart, ring, t0, t1) {
    chart.data.datasets.forEach((ds, k) => {
      const get = chart.$get[k], pts = ds.data;
      for (let i = 0; i < ring.length; i++) {  // reuse the point objects: no garbage at 4 Hz
        const p = pts[i] || (pts[i] = { x: 0, y: 0 });
        p.x = ring[i].t;
        p.y = get(ring[i]);
      }
      pts.length = ring.length;
    });
    chart.options.scales.x.min = t0;
    chart.options.scales.x.max = t1;
    chart.update('none');
  }

  function drawPlan(v) {
    const c = v.charts.plan, track = c.data.datasets[0].data, me = c.data.datasets[2].data;
    track.length = 0;
    for (const p of v.track) track.push(p);
    const s = v.last, n = s ? num(s.north_m) : NaN, e = s ? num(s.east_m) : NaN;
    me.length = 0;
    if (Number.isFinite(n) && Number.isFinite(e)) { track.push({ x: e, y: n }); me.push({ x: e, y: n }); }
    // Equal aspect: one metre is as long east as north.
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const ds of c.data.datasets) for (const p of ds.data) {
      x0 = Math.min(x0, p.x); x1 = Math.max(x1, p.x); y0 = Math.min(y0, p.y); y1 = Math.max(y1, p.y);
    }
    const a = c.chartArea;
    if (Number.isFinite(x0) && a && a.right > a.left && a.bottom > a.top) {
      const w = a.right - a.left, h = a.bottom - a.top;
      const m = Math.max((x1 - x0 + 10) * 1.1 / w, (y1 - y0 + 10) * 1.1 / h);  // metres per pixel
      const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      Object.assign(c.options.scales.x, { min: cx - m * w / 2, max: cx + m * w / 2 });
      Object.assign(c.options.scales.y, { min: cy - m * h / 2, max: cy + m * h / 2 });
    }
    c.update('none');
  }

  function drawJitter(v) {
    const c = v.charts.jitter, ds = c.data.datasets[0];
    const sel = v.bus ? arr(v.bus.ids).map(obj).find((x) => str(x.id) === v.canSel) : null;
    const hist = sel ? arr(sel.hist).map((x) => num(x) || 0) : [];
    const edges = sel ? arr(sel.hist_edges_s).map(num) : [];
    c.data.labels = hist.map((_, i) => (edges.length === hist.length + 1 ? ((edges[i] + edges[i + 1]) * 500).toFixed(1) : String(i)));
    ds.data = hist;
    c.update('none');
  }

  function drawCharts() {
    S.lastDraw = performance.now();
    if (!window.Chart) return;
    for (const v of S.vehicles) {
      if (!v.dirty) continue;
      v.dirty = false;
      const t1 = v.ring.length ? v.ring[v.ring.length - 1].t : 0, t0 = Math.max(0, t1 - S.history);
      for (const k of ['depth', 'attitude', 'heading', 'rpm', 'fins']) fillLine(v.charts[k], v.ring, t0, Math.max(t1, t0 + 1));
      drawPlan(v);
      drawJitter(v);
    }
    // What a redraw of every chart costs here (the browser test reports it).
    const ms = performance.now() - S.lastDraw, b = document.body.dataset;
    b.drawMs = ms.toFixed(2);
    b.drawMsMax = Math.max(ms, Number(b.drawMsMax || 0)).toFixed(2);
    b.drawSamples = String(S.vehicles.reduce((n, v) => n + v.ring.length, 0));
  }

  // One pending draw at a time (only its own callback clears the flag), at most every DRAW_MS.
  function queueDraw() {
    if (S.drawQueued) return;
    S.drawQueued = true;
    const wait = Math.max(0, S.lastDraw + DRAW_MS - performance.now());
    setTimeout(() => requestAnimationFrame(() => { S.drawQueued = false; drawCharts(); }), wait);
  }

  // ---- controls ----
  const EXAMPLE_FAULT = { name: 'fin-jam-live', kind: 'fin_stuck', target: { fin: 1 }, params: { angle_deg: 8 }, trigger: { at_s: 0 } };

  function selectedVehicle() {
    const v = S.vehicles[Number($('vehicle').value)] || S.vehicles[0];
    return v ? v.name : '';
  }
  function selectedScenario() { return S.hello ? obj(arr(S.hello.scenarios)[Number($('scenario').value)]) : {}; }
  function prefillFromScenario() {
    const f = arr(selectedScenario().faults)[0];
    if (!f) return;
    $('fault-json').value = JSON.stringify(f);
    const k = arr(S.hello.fault_kinds).indexOf(obj(f).kind);  // the kind select follows the text
    if (k >= 0) $('fault-kind').value = String(k);
  }

  function wireControls() {
    $('fault-json').value = JSON.stringify(EXAMPLE_FAULT);
    $('pause').addEventListener('click', () => send('pause', {}));
    $('resume').addEventListener('click', () => send('resume', {}));
    $('scenario').addEventListener('change', () => { prefillFromScenario(); S.jsonEdited = false; });
    $('fault-json').addEventListener('input', () => { S.jsonEdited = true; });
    $('add-scenario').addEventListener('click', () => {
      const sc = selectedScenario();
      if (!Array.isArray(sc.faults)) { showError('no scenario selected'); return; }
      send('add-fault', withVehicle({ faults: sc.faults }, selectedVehicle()));
    });
    // Choosing a kind rewrites the "kind" of the fault in the text box, when it parses.
    $('fault-kind').addEventListener('change', () => {
      const kind = $('fault-kind').selectedOptions[0];
      try {
        const f = JSON.parse($('fault-json').value);
        if (kind && f && typeof f === 'object') { f.kind = kind.textContent; $('fault-json').value = JSON.stringify(f); }
      } catch (e) { /* left as typed */ }
    });
    $('add-fault').addEventListener('click', () => {
      let f;
      try { f = JSON.parse($('fault-json').value); } catch (e) { showError('fault JSON: ' + e.message); return; }
      if (!f || typeof f !== 'object' || Array.isArray(f)) { showError('fault JSON: an object {...} is needed'); return; }
      send('add-fault', withVehicle({ fault: f }, selectedVehicle()));
    });
  }

  if (window.Chart) initChartDefaults();
  wireControls();
  connect();
})();
