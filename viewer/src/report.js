// The run report's plots: training curves (reward, success, losses against environment steps) and
// per-split success bars, drawn with Chart.js from the JSON that core/report.cpp embeds; its
// sortable tables (a click on a column sorts by it, again reverses).
import {
  Chart, BarController, BarElement, LineController, LineElement, PointElement, CategoryScale, LinearScale,
  Legend, Tooltip, Title,
} from 'chart.js';

Chart.register(BarController, BarElement, LineController, LineElement, PointElement, CategoryScale, LinearScale,
  Legend, Tooltip, Title);

const errors = [];
window.addEventListener('error', (e) => errors.push(String(e.message || e)));
const data = JSON.parse(document.getElementById('dextrack-report').textContent);
const charts = [];
const palette = ['#3b5b92', '#d9822b', '#2e9b5f', '#9b2e6f', '#777777', '#b5a300'];

function canvas(title) {
  const figure = document.createElement('figure');
  const c = document.createElement('canvas');
  c.width = 560;
  c.height = 300;
  figure.appendChild(c);
  document.getElementById('plots').appendChild(figure);
  return c;
}

function chart(title, config) {
  config.options = Object.assign({ animation: false, responsive: false,
    plugins: { title: { display: true, text: title }, legend: { position: 'bottom' } } }, config.options || {});
  charts.push(new Chart(canvas(title), config));
}

// Per-split success, one bar per success threshold.
if (data.splits && data.splits.length) {
  chart('success per split (%)', {
    type: 'bar',
    data: {
      labels: data.splits.map((s) => s.split),
      datasets: data.thresholds.map((t, k) => ({
        label: t, backgroundColor: palette[k % palette.length], data: data.splits.map((s) => s.success[k]),
      })).concat(data.thresholds.map((t, k) => ({
        // The static-object floor of the same sequences: what every result must clear.
        label: 'floor ' + t, backgroundColor: '#bbbbbb', data: data.splits.map((s) => (s.floor || [])[k]),
      }))),
    },
    options: { scales: { y: { min: 0, max: 100 } } },
  });
}

// Training curves against environment steps.
const train = data.training;
if (train && train.transitions && train.transitions.length) {
  const line = (label, values, k) => ({ label, data: values, borderColor: palette[k], pointRadius: 0, borderWidth: 1.5,
    spanGaps: true });
  const x = { type: 'linear', title: { display: true, text: 'environment steps (transitions)' } };
  const xy = (values) => train.transitions.map((t, i) => ({ x: t, y: values[i] }));
  chart('mean reward per step', { type: 'line', data: { datasets: [line('reward', xy(train.mean_reward), 0)] },
    options: { scales: { x } } });
  chart('success (%)', { type: 'line', data: { datasets: [
    line('training episodes', xy(train.episode_success), 0),
    line('validation', xy(train.val_success), 1)] }, options: { scales: { x, y: { min: 0, max: 100 } } } });
  chart('losses', { type: 'line', data: { datasets: [
    line('policy', xy(train.policy_loss), 0), line('value', xy(train.value_loss), 1),
    line('imitation', xy(train.imitation_loss), 2)] }, options: { scales: { x } } });
}

// Sorting: numbers as numbers (an empty or non-numeric cell last), text as text.
function sortBy(table, column) {
  const rows = Array.from(table.rows).slice(1);
  const key = (row) => row.cells[column].textContent.trim();
  const ascending = table.dataset.sorted !== String(column);
  const value = (text) => (text === '' || isNaN(+text) ? null : +text);
  rows.sort((a, b) => {
    const x = value(key(a)), y = value(key(b));
    const order = x !== null && y !== null ? x - y : x !== null ? -1 : y !== null ? 1 : key(a).localeCompare(key(b));
    return ascending ? order : -order;
  });
  for (const row of rows) row.parentNode.appendChild(row);
  table.dataset.sorted = ascending ? String(column) : '';
}
for (const table of document.querySelectorAll('table.sortable')) {
  Array.from(table.rows[0].cells).forEach((cell, column) => { cell.onclick = () => sortBy(table, column); });
}

if (location.hash === '#selftest') {
  const drawn = charts.filter((c) => {
    const ctx = c.canvas.getContext('2d');
    const px = ctx.getImageData(0, 0, c.canvas.width, c.canvas.height).data;
    for (let i = 3; i < px.length; i += 4) if (px[i] !== 0) return true;
    return false;
  }).length;
  // The sequence table sorts by T_err when its header is clicked.
  const table = document.getElementById('sequences');
  let sorted = 'none';
  if (table) {
    const column = Array.from(table.rows[0].cells).findIndex((c) => c.textContent.startsWith('T_err'));
    table.rows[0].cells[column].click();
    const values = Array.from(table.rows).slice(1).map((r) => +r.cells[column].textContent);
    sorted = values.every((v, i) => i === 0 || values[i - 1] <= v) ? 'yes' : 'no';
  }
  const ok = errors.length === 0 && charts.length > 0 && drawn === charts.length && sorted !== 'no';
  document.title = `REPORT ${ok ? 'PASS' : 'FAIL'} charts=${charts.length} drawn=${drawn} errors=${errors.length}` +
    (errors.length ? ': ' + errors.join(' | ') : '') + ` sequences_sorted=${sorted}`;
}
