// The replay of one dock6d run: a 3D scene from telemetry (the arm by
// forward kinematics of the exported chain), the behavior tree at the
// scrubbed time from the trace, plots with a cursor, the camera video and
// the outcome. Data: the JSON in #dock6d-run (app/replay/replay.cpp).
//
// For tests, #scene-state holds the scene at the shown time as JSON (the
// telemetry row shown, the rig angle, the end dock's pose in the table
// frame, the located dock offset), and body[data-ready] is set once the
// page has drawn.
(function () {
  'use strict';
  var timing = {script_start_ms: performance.now()};
  var D = JSON.parse(document.getElementById('dock6d-run').textContent);
  var tel = D.telemetry;
  var T = tel.t_s || [];
  var N = T.length;
  var tEnd = N ? T[N - 1] : 0;
  var W = D.world;
  var chain = D.chain;
  var R = W.bar_half_length_m, H = W.pivot_height_m, S = W.bar_section_m;
  var qcols = [];
  for (var i = 0; tel['q' + i + '_rad']; ++i) qcols.push(tel['q' + i + '_rad']);
  // Joint columns declared for modules that were never aggregated stay empty.
  var plottedJoints = qcols.filter(function (col) {
    return col.some(function (v) { return v !== null; });
  });

  // --- poses: {r: row-major 3x3, p: [x, y, z]} ---
  function mul(a, b) {
    var r = new Array(9), p = new Array(3);
    for (var i = 0; i < 3; ++i) {
      for (var j = 0; j < 3; ++j)
        r[3 * i + j] = a.r[3 * i] * b.r[j] + a.r[3 * i + 1] * b.r[3 + j] + a.r[3 * i + 2] * b.r[6 + j];
      p[i] = a.r[3 * i] * b.p[0] + a.r[3 * i + 1] * b.p[1] + a.r[3 * i + 2] * b.p[2] + a.p[i];
    }
    return {r: r, p: p};
  }
  function rotZ(q) {
    var c = Math.cos(q), s = Math.sin(q);
    return {r: [c, -s, 0, s, c, 0, 0, 0, 1], p: [0, 0, 0]};
  }
  function trans(x, y, z) { return {r: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [x, y, z]}; }
  var I = trans(0, 0, 0);
  function apply(a, v) {
    return [a.r[0] * v[0] + a.r[1] * v[1] + a.r[2] * v[2] + a.p[0],
            a.r[3] * v[0] + a.r[4] * v[1] + a.r[5] * v[2] + a.p[1],
            a.r[6] * v[0] + a.r[7] * v[1] + a.r[8] * v[2] + a.p[2]];
  }

  // The arm base at rig angle a: Rz(a) * (R, 0, H) (world/sim: base_frame).
  function armBase(a) { return mul(rotZ(a), trans(R, 0, H)); }
  // C_k = C_{k-1} * step_k * Rz(q_k) in the arm-base frame (ChainKinematics).
  function jointFrames(q) {
    var c = I, out = [];
    for (var k = 0; k < q.length; ++k) {
      c = mul(mul(c, chain.steps[k]), rotZ(q[k]));
      out.push(c);
    }
    return out;
  }
  function frameOf(frames, ref) { return mul(ref.joint < 0 ? I : frames[ref.joint], ref.offset); }

  // --- telemetry rows ---
  function rowAt(t) {
    if (!N || t < T[0]) return 0;
    var lo = 0, hi = N - 1;
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (T[mid] <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function jointsAt(row) {
    var q = [];
    for (var k = 0; k < qcols.length; ++k) {
      var v = qcols[k][row];
      if (v === null || v === undefined) break;
      q.push(v);
    }
    return q;
  }
  // The wheel's angle: its speed integrated over the telemetry (not recorded).
  var wheelAngle = new Float64Array(N);
  for (var w = 1; w < N; ++w)
    wheelAngle[w] = wheelAngle[w - 1] +
        0.5 * ((tel.wheel_speed_rad_s[w] || 0) + (tel.wheel_speed_rad_s[w - 1] || 0)) * (T[w] - T[w - 1]);

  // The scene at a telemetry row, as numbers (what is drawn and what the test reads).
  function sceneAt(row) {
    var q = jointsAt(row);
    var rig = N ? tel.rig_angle_rad[row] : 0;
    var grown = q.length > chain.dof_initial;
    var q6 = q.slice(0, grown ? chain.steps.length : Math.min(q.length, chain.dof_initial));
    var base = armBase(rig);
    var frames = jointFrames(q6);
    var endRef = grown ? chain.end_dock_grown : chain.end_dock_initial;
    var ok = q6.length >= (grown ? chain.steps.length : chain.dof_initial);
    var endDock = ok ? mul(base, frameOf(frames, endRef)) : null;
    var cam = ok ? mul(base, frameOf(frames, chain.camera)) : null;
    var links = [];
    chain.links.forEach(function (l) {
      if (!ok || (l.module >= chain.modules_initial && !grown)) return;
      links.push({module: l.module, pose: mul(base, frameOf(frames, {joint: l.joint, offset: l.box})), size: l.size});
    });
    var targetDock = null;
    var ox = tel.dock_offset_x_mm, oy = tel.dock_offset_y_mm, oz = tel.dock_offset_z_mm;
    if (endDock && !grown && ox && ox[row] !== null)
      targetDock = apply(endDock, [ox[row] / 1000, oy[row] / 1000, oz[row] / 1000]);
    return {row: row, t: N ? T[row] : 0, rig: rig, q: q, grown: grown, base: base, endDock: endDock,
            camera: cam, links: links, targetDock: targetDock, wheel: wheelAngle[row] || 0};
  }

  // --- the outcome ---
  function fmt(v, d) { return (typeof v === 'number' && isFinite(v)) ? v.toFixed(d) : '-'; }
  function esc(s) {
    return String(s === undefined || s === null ? '' : s).replace(/[&<>"]/g, function (c) {
      return {'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'}[c];
    });
  }
  (function outcome() {
    var s = D.summary || {};
    var st = s.status || 'unknown';
    document.getElementById('outcome').innerHTML =
        '<h1>' + esc(s.scenario || 'run') + ' <small>seed ' + esc(s.seed) + ', mission ' + esc(s.mission) +
        '</small> <span class="badge ' + esc(st) + '" id="outcome-status">' + esc(st) + '</span></h1>' +
        '<div class="facts">' +
        (s.failure_reason ? '<span>reason: <b id="outcome-reason">' + esc(s.failure_reason) + '</b></span>' : '') +
        (s.failure_message ? '<span>' + esc(s.failure_message) + '</span>' : '') +
        '<span>dock error: <b>' + fmt(s.dock_error_mm, 2) + ' mm, ' + fmt(s.dock_error_deg, 2) + ' deg</b></span>' +
        '<span>evaluator: docked <b>' + (s.docked ? 'yes' : 'no') + '</b>, lifted <b>' + (s.lifted ? 'yes' : 'no') +
        '</b>' + (s.time_to_dock_s >= 0 ? ', latched at ' + fmt(s.time_to_dock_s, 2) + ' s' : '') + '</span>' +
        '<span>sim time ' + fmt(s.sim_time_s, 1) + ' s (wall ' + fmt(s.wall_time_s, 1) + ' s)</span>' +
        (s.category ? '<span>category ' + esc(s.category) + (s.drawn_from ? ' (drawn from ' + esc(s.drawn_from) + ')' : '') + '</span>' : '') +
        '</div>';
  })();

  // --- the behavior tree from the trace ---
  var trace = D.trace || {nodes: [], events: []};
  var nodes = {};  // path -> {path, label, children, ev: {t, status, succ, fail, ticks}}
  function nodeFor(path) {
    if (nodes[path]) return nodes[path];
    var cut = path.lastIndexOf('/');
    var n = {path: path, label: path.slice(cut + 1) || '/', children: [], order: Object.keys(nodes).length,
             t: [], status: [], succ: [], fail: [], ticks: [], el: null, shown: null};
    nodes[path] = n;
    if (cut > 0) nodeFor(path.slice(0, cut)).children.push(n);
    return n;
  }
  // The mission's tree (tree.txt) first, in its order; then what only the trace names.
  (D.tree || []).forEach(function (e) { nodeFor(e.path).params = e.params; });
  trace.nodes.forEach(nodeFor);
  trace.events.forEach(function (e) {
    var n = nodes[trace.nodes[e[1]]];
    var k = n.t.length;
    var prev = k ? n.status[k - 1] : 'IDLE';
    var st = e[2], extra = e[5];
    n.t.push(e[0]);
    n.status.push(st);
    n.succ.push((k ? n.succ[k - 1] : 0) + (st === 'SUCCESS' ? 1 : 0));
    n.fail.push((k ? n.fail[k - 1] : 0) + (st === 'FAILURE' ? 1 : 0));
    // A tick from rest (an activation): the node left IDLE, or was ticked
    // again after it had finished; the ticks of a node that stays RUNNING
    // change no status and are not in the trace.
    var started = st !== 'IDLE' && prev !== 'RUNNING';
    var ticks = (k ? n.ticks[k - 1] : 0) + (started ? 1 : 0);
    if (extra && typeof extra.ticks === 'number') ticks = extra.ticks;  // the executive's own count
    n.ticks.push(ticks);
  });
  function childIndex(n) {
    // tree.txt's order when there is one; else the child index in the path.
    if (D.tree && D.tree.length) return n.order;
    var m = /\[(\d+)\]$/.exec(n.label);
    return m ? +m[1] : n.order;
  }
  var roots = Object.keys(nodes).map(function (p) { return nodes[p]; })
      .filter(function (n) { return n.path.lastIndexOf('/') <= 0; });
  var panel = document.getElementById('tree-panel');
  function build(list, parentEl) {
    var ul = document.createElement('ul');
    list.sort(function (a, b) { return childIndex(a) - childIndex(b); });
    list.forEach(function (n) {
      var li = document.createElement('li');
      li.setAttribute('data-path', n.path);
      var row = document.createElement('div');
      row.innerHTML = '<span class="st st-IDLE">IDLE</span><span class="label"></span><span class="counts"></span>';
      row.querySelector('.label').textContent = n.label;
      if (n.params) {
        var params = document.createElement('span');
        params.className = 'params';
        params.textContent = ' ' + n.params;
        row.appendChild(params);
      }
      row.addEventListener('click', function () { jumpToNext(n); });
      li.appendChild(row);
      n.el = li;
      if (n.children.length) build(n.children, li);
      ul.appendChild(li);
    });
    parentEl.appendChild(ul);
  }
  build(roots, panel);
  function lastIndex(arr, t) {
    var lo = 0, hi = arr.length - 1, at = -1;
    while (lo <= hi) {
      var mid = (lo + hi) >> 1;
      if (arr[mid] <= t) { at = mid; lo = mid + 1; } else hi = mid - 1;
    }
    return at;
  }
  function updateTree(t) {
    Object.keys(nodes).forEach(function (p) {
      var n = nodes[p];
      var k = lastIndex(n.t, t);
      var st = k < 0 ? 'IDLE' : n.status[k];
      var key = st + '|' + k;
      if (n.shown === key) return;
      n.shown = key;
      n.el.setAttribute('data-status', st);
      var badge = n.el.firstChild.querySelector('.st');
      badge.className = 'st st-' + st;
      badge.textContent = st;
      var ticks = k < 0 ? 0 : n.ticks[k], succ = k < 0 ? 0 : n.succ[k], fail = k < 0 ? 0 : n.fail[k];
      n.el.setAttribute('data-ticks', ticks);
      n.el.setAttribute('data-successes', succ);
      n.el.setAttribute('data-failures', fail);
      n.el.firstChild.querySelector('.counts').textContent =
          'ticks ' + ticks + ' \u00b7 success ' + succ + ' \u00b7 failure ' + fail;
    });
  }
  function jumpToNext(n) {
    for (var k = 0; k < n.t.length; ++k)
      if (n.t[k] > current + 1e-9) { setTime(n.t[k], true); return; }
  }

  // --- the 3D scene ---
  var three = null;
  function makeScene() {
    if (!window.THREE) { note('three.js did not load'); return null; }
    var el = document.getElementById('scene');
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    } catch (e) {
      note('no WebGL here: the scene is computed (see #scene-state) but not drawn');
      return null;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(el.clientWidth, el.clientHeight);
    el.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0xdfe6ee);
    var cam = new THREE.PerspectiveCamera(45, el.clientWidth / el.clientHeight, 0.01, 50);
    cam.up.set(0, 0, 1);
    cam.position.set(0.95, -0.85, 0.7);
    var controls = new THREE.OrbitControls(cam, renderer.domElement);
    controls.target.set(0.4, 0, 0.2);
    controls.update();
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(1, -2, 3);
    scene.add(sun);
    function box(size, color, parent) {
      var m = new THREE.Mesh(new THREE.BoxGeometry(size[0], size[1], size[2]),
                             new THREE.MeshLambertMaterial({color: color}));
      (parent || scene).add(m);
      return m;
    }
    var ts = W.table_size_m;
    box([ts[0], ts[1], 0.01], 0xc8b89a).position.set(0, 0, -0.005);
    box([0.03, 0.03, H - S / 2], 0x6e6e6e).position.set(0, 0, (H - S / 2) / 2);
    var rig = new THREE.Group();
    scene.add(rig);
    box([2 * R, S, S], 0x8c8c8c, rig).position.set(0, 0, H);
    var ma = W.system_a_module_size_m;
    box(ma, 0xc86e28, rig).position.set(-R, 0, H - S / 2 - ma[2] / 2);
    var wheel = new THREE.Group();
    wheel.position.set(-R, 0, H + S / 2 + 0.015);
    rig.add(wheel);
    var wr = W.wheel_radius_m;
    box([2 * wr, 0.012, 0.012], 0xc82828, wheel);
    box([0.03, 0.03, 0.03], 0xc82828, wheel).position.set(wr, 0, 0);
    box([0.03, 0.03, 0.03], 0xc82828, wheel).position.set(-wr, 0, 0);
    function placed(size, color) {
      var m = box(size, color);
      m.matrixAutoUpdate = false;
      return m;
    }
    var links = chain.links.map(function (l) {
      return placed(l.size, l.module >= chain.modules_initial ? 0x3cb44b : 0x3a6fc4);
    });
    var target = D.target.boxes.map(function (b) { return placed(b.size, 0x3cb44b); });
    function disc(color) {
      var m = new THREE.Mesh(new THREE.CylinderGeometry(0.03, 0.03, 0.004, 24),
                             new THREE.MeshLambertMaterial({color: color}));
      m.matrixAutoUpdate = false;
      scene.add(m);
      return m;
    }
    var endDisc = disc(0xffd700), targetDisc = disc(0xff00aa);
    if (D.target.wedge) {
      var v = D.target.wedge, g = new THREE.Geometry();
      v.forEach(function (p) { g.vertices.push(new THREE.Vector3(p[0], p[1], p[2])); });
      [[0, 2, 1], [0, 3, 2], [0, 1, 4], [1, 2, 5], [1, 5, 4], [2, 3, 5], [3, 0, 4], [3, 4, 5]]
          .forEach(function (f) { g.faces.push(new THREE.Face3(f[0], f[1], f[2])); });
      g.computeFaceNormals();
      scene.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({color: 0xa0522d, side: THREE.DoubleSide})));
    }
    // The camera's frustum (OpenCV frame: x right, y down, z forward), 0.15 m deep.
    var c = W.camera, d = 0.15, pts = [];
    var corners = [[0, 0], [c.width_px, 0], [c.width_px, c.height_px], [0, c.height_px]].map(function (u) {
      return new THREE.Vector3((u[0] - c.cx) / c.fx * d, (u[1] - c.cy) / c.fy * d, d);
    });
    var o = new THREE.Vector3(0, 0, 0);
    for (var k = 0; k < 4; ++k) pts.push(o, corners[k], corners[k], corners[(k + 1) % 4]);
    var fg = new THREE.BufferGeometry().setFromPoints(pts);
    var frustum = new THREE.LineSegments(fg, new THREE.LineBasicMaterial({color: 0x111111}));
    frustum.matrixAutoUpdate = false;
    scene.add(frustum);
    window.addEventListener('resize', function () {
      renderer.setSize(el.clientWidth, el.clientHeight);
      cam.aspect = el.clientWidth / el.clientHeight;
      cam.updateProjectionMatrix();
      render();
    });
    function render() { renderer.render(scene, cam); }
    controls.addEventListener('change', render);
    return {render: render, camera: cam, controls: controls, rig: rig, wheel: wheel, links: links, target: target, endDisc: endDisc,
            targetDisc: targetDisc, frustum: frustum};
  }
  function setMatrix(m, pose, extra) {
    var r = pose.r, p = pose.p;
    m.matrix.set(r[0], r[1], r[2], p[0], r[3], r[4], r[5], p[1], r[6], r[7], r[8], p[2], 0, 0, 0, 1);
    if (extra) m.matrix.multiply(extra);
    m.matrixWorldNeedsUpdate = true;
  }
  var discTurn = null;  // cylinders lie along y; the dock normal is z
  // "Turn with the rig": the view turns about the pivot as the bar does, so
  // the arm stays where it was on the screen.
  var follow = document.getElementById('follow'), viewRig = 0;  // the start view is for bar angle 0
  function turnView(rig) {
    if (follow.checked && rig !== viewRig) {
      var q = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 0, 1), rig - viewRig);
      three.camera.position.applyQuaternion(q);
      three.controls.target.applyQuaternion(q);
      three.camera.up.set(0, 0, 1);
      three.controls.update();
    }
    viewRig = rig;
  }
  function drawScene(s) {
    if (!three) return;
    turnView(s.rig);
    if (!discTurn) discTurn = new THREE.Matrix4().makeRotationX(Math.PI / 2);
    three.rig.rotation.z = s.rig;
    three.wheel.rotation.z = s.wheel;
    var shown = 0;
    s.links.forEach(function (l, i) { setMatrix(three.links[i], l.pose); three.links[i].visible = true; shown = i + 1; });
    for (var k = shown; k < three.links.length; ++k) three.links[k].visible = false;
    if (s.endDock) { setMatrix(three.endDisc, s.endDock, discTurn); three.endDisc.visible = true; }
    else three.endDisc.visible = false;
    if (s.camera) { setMatrix(three.frustum, s.camera); three.frustum.visible = true; }
    else three.frustum.visible = false;
    var tg = D.target;
    var place = tg.place;
    if (s.targetDock) {
      // The true dock position from telemetry, the placement's orientation.
      var a = apply({r: place.r, p: [0, 0, 0]}, tg.dock_a_in_place.p);
      place = {r: place.r, p: [s.targetDock[0] - a[0], s.targetDock[1] - a[1], s.targetDock[2] - a[2]]};
    }
    var showTarget = !s.grown;
    tg.boxes.forEach(function (b, i) {
      setMatrix(three.target[i], mul(place, b.box));
      three.target[i].visible = showTarget;
    });
    setMatrix(three.targetDisc, mul(place, tg.dock_a_in_place), discTurn);
    three.targetDisc.visible = showTarget;
    three.render();
  }
  function note(text) { document.getElementById('scene-note').textContent = text; }

  // --- plots ---
  var deg = 180 / Math.PI;
  var plotSpecs = [
    {title: 'rig angle (deg)', series: [{v: tel.rig_angle_rad, k: deg, c: '#1f4e9c', n: 'rig'}]},
    {title: 'wheel speed (rad/s)', series: [{v: tel.wheel_speed_rad_s, k: 1, c: '#c0392b', n: 'wheel'}]},
    {title: 'blob error E (px)', series: [{v: tel.blob_error_px, k: 1, c: '#8e44ad', n: 'E'}]},
    // True (telemetry) and located (what the skills estimated: the last
    // locate's target seen from the end dock; app/replay/replay.cpp), dashed.
    {title: 'dock offset, target dock in the end dock frame (mm): true, located (dashed)',
     series: [{v: tel.dock_offset_x_mm, k: 1, c: '#c0392b', n: 'x'}, {v: tel.dock_offset_y_mm, k: 1, c: '#2e8540', n: 'y'},
              {v: tel.dock_offset_z_mm, k: 1, c: '#1f4e9c', n: 'z'},
              {v: tel.located_offset_x_mm, k: 1, c: '#c0392b', n: 'located x', dash: true},
              {v: tel.located_offset_y_mm, k: 1, c: '#2e8540', n: 'located y', dash: true},
              {v: tel.located_offset_z_mm, k: 1, c: '#1f4e9c', n: 'located z', dash: true}]},
    {title: 'joint angles (deg)', series: plottedJoints.map(function (col, i) {
      return {v: col, k: deg, c: 'hsl(' + (i * 47 % 360) + ',65%,42%)', n: 'q' + i};
    })}
  ];
  var plots = plotSpecs.map(function (spec) {
    var box = document.createElement('div');
    box.className = 'plot';
    box.innerHTML = '<div><b></b></div><div class="plot-area"><canvas></canvas><div class="cursor"></div></div>' +
        '<div class="legend"></div>';
    box.querySelector('b').textContent = spec.title;
    document.getElementById('plots').appendChild(box);
    var canvas = box.querySelector('canvas');
    var lo = Infinity, hi = -Infinity;
    spec.series.forEach(function (s) {
      if (!s.v) return;
      for (var i = 0; i < N; ++i) {
        var y = s.v[i];
        if (y === null) continue;
        y *= s.k;
        if (y < lo) lo = y;
        if (y > hi) hi = y;
      }
    });
    if (!(lo <= hi)) { lo = 0; hi = 1; }
    if (hi - lo < 1e-9) { lo -= 1; hi += 1; }
    return {spec: spec, canvas: canvas, cursor: box.querySelector('.cursor'), legend: box.querySelector('.legend'),
            lo: lo, hi: hi, drawn: false};
  });
  function drawPlotBase(p) {
    var c = p.canvas, w = c.clientWidth || 400, h = c.clientHeight || 150;
    c.width = w; c.height = h;
    var g = c.getContext('2d');
    g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
    var x0 = 44, x1 = w - 6, y0 = 6, y1 = h - 16;
    p.map = {x: function (t) { return x0 + (tEnd > 0 ? t / tEnd : 0) * (x1 - x0); },
             y: function (v) { return y1 - (v - p.lo) / (p.hi - p.lo) * (y1 - y0); }, y0: y0, y1: y1};
    g.strokeStyle = '#ccd'; g.strokeRect(x0, y0, x1 - x0, y1 - y0);
    g.fillStyle = '#556'; g.font = '10px sans-serif';
    g.fillText(p.hi.toPrecision(3), 2, y0 + 8); g.fillText(p.lo.toPrecision(3), 2, y1);
    g.fillText('0', x0, h - 4); g.fillText(tEnd.toFixed(0) + ' s', x1 - 30, h - 4);
    p.spec.series.forEach(function (s) {
      if (!s.v) return;
      g.strokeStyle = s.c; g.lineWidth = 1.2; g.setLineDash(s.dash ? [5, 3] : []); g.beginPath();
      var pen = false;
      for (var i = 0; i < N; ++i) {
        var v = s.v[i];
        if (v === null) { pen = false; continue; }
        var x = p.map.x(T[i]), y = p.map.y(v * s.k);
        if (pen) g.lineTo(x, y); else g.moveTo(x, y);
        pen = true;
      }
      g.stroke();
    });
    p.cursor.style.top = y0 + 'px';
    p.cursor.style.height = (y1 - y0) + 'px';
    p.drawn = true;
  }
  function drawPlotCursor(p, row) {
    // The curves are drawn once; the cursor is a line over them.
    if (!p.drawn) drawPlotBase(p);
    p.cursor.style.left = p.map.x(current).toFixed(1) + 'px';
    p.legend.innerHTML = p.spec.series.map(function (s) {
      var v = s.v ? s.v[row] : null;
      return '<span style="color:' + s.c + '">' + s.n + ' ' + (v === null || v === undefined ? '-' : (v * s.k).toFixed(2)) + '</span>';
    }).join(' &nbsp; ');
  }
  window.addEventListener('resize', function () { plots.forEach(function (p) { p.drawn = false; }); update(); });

  // --- the camera video (video time = simulated time) ---
  var video = document.getElementById('camera-video');
  if (D.video) {
    video.src = D.video;
    document.getElementById('video-title').textContent = 'Arm camera (from video.mp4)';
  } else {
    video.style.display = 'none';
    document.getElementById('video-title').textContent =
        D.video_note ? 'Video: ' + D.video_note : 'Video: none recorded (dock6d run --video)';
  }
  function syncVideo(playing) {
    if (!D.video || !(video.readyState >= 1)) return;
    var t = Math.min(current, video.duration || current);
    if (!playing || Math.abs(video.currentTime - t) > 0.3) {
      try { video.currentTime = t; } catch (e) { /* not seekable yet */ }
    }
  }

  // --- time ---
  var current = 0, playing = false, lastFrame = 0;
  var scrub = document.getElementById('scrub');
  scrub.max = String(tEnd);
  var stateEl = document.getElementById('scene-state');
  // The located dock offset at a row ([x, y, z] mm), or null before the first locate.
  function locatedAt(row) {
    var x = tel.located_offset_x_mm;
    if (!x || x[row] === null || x[row] === undefined) return null;
    return [x[row], tel.located_offset_y_mm[row], tel.located_offset_z_mm[row]];
  }
  function update() {
    var row = rowAt(current);
    var s = sceneAt(row);
    document.getElementById('time-label').textContent = 't = ' + current.toFixed(2) + ' s / ' + tEnd.toFixed(1);
    scrub.value = String(current);
    var a0 = performance.now();
    updateTree(current);
    var a1 = performance.now();
    drawScene(s);
    var a2 = performance.now();
    plots.forEach(function (p) { drawPlotCursor(p, row); });
    var a3 = performance.now();
    if (!timing.tree_ms) { timing.tree_ms = a1 - a0; timing.draw_ms = a2 - a1; timing.plots_ms = a3 - a2; }
    syncVideo(playing);
    stateEl.textContent = JSON.stringify({
      t: current, row: row, row_t: s.t, rig_angle_rad: s.rig, dof: s.q.length, grown: s.grown,
      end_dock_m: s.endDock ? s.endDock.p : null, end_dock_r: s.endDock ? s.endDock.r : null,
      target_dock_m: s.targetDock, located_offset_mm: locatedAt(row), drawn: !!three
    });
  }
  function setTime(t, writeHash) {
    current = Math.max(0, Math.min(tEnd, +t || 0));
    if (writeHash && history.replaceState) history.replaceState(null, '', '#t=' + current.toFixed(2));
    update();
  }
  function timeFromHash() {
    var m = /(?:^#|&)t=([0-9.eE+-]+)/.exec(location.hash);
    return m ? parseFloat(m[1]) : 0;
  }
  scrub.addEventListener('input', function () { setTime(parseFloat(scrub.value), true); });
  window.addEventListener('hashchange', function () { setTime(timeFromHash(), false); });
  var playButton = document.getElementById('play');
  playButton.addEventListener('click', function () {
    playing = !playing;
    playButton.textContent = playing ? 'Pause' : 'Play';
    if (playing && current >= tEnd) current = 0;
    lastFrame = 0;
    if (playing) requestAnimationFrame(step);
  });
  function step(now) {
    if (!playing) return;
    if (lastFrame) {
      var speed = parseFloat(document.getElementById('speed').value);
      current = Math.min(tEnd, current + (now - lastFrame) / 1000 * speed);
      update();
      if (current >= tEnd) { playing = false; playButton.textContent = 'Play'; }
    }
    lastFrame = now;
    if (playing) requestAnimationFrame(step);
  }

  timing.panels_ms = performance.now();
  three = makeScene();
  timing.scene_ms = performance.now();
  setTime(timeFromHash(), false);
  timing.first_frame_ms = performance.now();
  document.body.setAttribute('data-timing', JSON.stringify(timing));
  document.getElementById('console-errors').textContent = window.DOCK6D_ERRORS.join('\n');
  // Milliseconds from the start of navigation to the first drawn frame.
  document.body.setAttribute('data-open-ms', String(Math.round(performance.now())));
  document.body.setAttribute('data-ready', '1');
})();
