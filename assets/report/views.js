(function () {
  // Scene scripts call graspforgeScene(id, base64) once loaded: the bytes become a
  // blob URL that the view's <model-viewer> reads (a page opened from disk may not
  // fetch the .glb itself).
  var urls = {}, waiting = {};
  window.graspforgeScene = function (id, b64) {
    if (!waiting[id]) return; // its view was closed while the script loaded
    var s = atob(b64), a = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) a[i] = s.charCodeAt(i);
    var still = null;
    try { still = unskinned(a); } catch (e) { console.warn("graspforge report: " + id + ": " + e); }
    urls[id] = {
      scene: URL.createObjectURL(new Blob([a], { type: "model/gltf-binary" })),
      still: still && URL.createObjectURL(new Blob([still], { type: "model/gltf-binary" })),
    };
    var w = waiting[id] || [];
    delete waiting[id];
    w.forEach(function (f) { f(urls[id]); });
  };
  // A default-hand scene says its mesh without the skin is the grasp itself: shown
  // so until its closing is played, as skinned meshes are slow to show the first
  // time on a software renderer. Null for any other scene.
  function unskinned(a) {
    var view = new DataView(a.buffer), n = view.getUint32(12, true);
    var doc = JSON.parse(new TextDecoder().decode(a.subarray(20, 20 + n)));
    var skin = (doc.skins || [])[0];
    if (!(skin && skin.extras && skin.extras.graspforge_rest_is_the_grasp)) return null;
    delete doc.skins;
    delete doc.animations;
    doc.nodes.forEach(function (node) { delete node.skin; });
    doc.meshes.forEach(function (m) {
      m.primitives.forEach(function (p) { delete p.attributes.JOINTS_0; delete p.attributes.WEIGHTS_0; });
    });
    var text = new TextEncoder().encode(JSON.stringify(doc));
    var pad = (4 - (text.length % 4)) % 4, rest = a.subarray(20 + n);
    var out = new Uint8Array(20 + text.length + pad + rest.length);
    out.set(a.subarray(0, 20));
    out.set(text, 20);
    out.fill(32, 20 + text.length, 20 + text.length + pad);
    out.set(rest, 20 + text.length + pad);
    var head = new DataView(out.buffer);
    head.setUint32(8, out.length, true);
    head.setUint32(12, text.length + pad, true);
    return out;
  }
  function scene(v, done) {
    var id = v.dataset.id;
    if (urls[id]) return done(urls[id]);
    if (waiting[id]) { waiting[id].push(done); return; }
    waiting[id] = [done];
    var s = document.createElement("script");
    s.src = v.dataset.scene;
    s.dataset.view = id;
    s.onerror = function () {
      v.dataset.state = "error";
      console.error("graspforge report: " + v.dataset.scene + " is missing");
      settled(v);
    };
    document.head.appendChild(s);
  }
  // One view loads at a time, in the order they were asked for: the one in front of
  // the reader shows first rather than all of them late.
  var queue = [], busy = null;
  function next() {
    busy = null;
    while (queue.length && !busy) {
      var v = queue.shift();
      if (v.dataset.state === "queued") { busy = v; load(v); }
    }
  }
  function open(v) {
    if (v.dataset.state) return;
    v.dataset.state = "queued";
    queue.push(v);
    if (!busy) next();
  }
  function settled(v) { if (busy === v) next(); }
  function load(v) {
    v.dataset.state = "loading";
    scene(v, function (u) {
      if (v.dataset.state !== "loading") return settled(v);
      var url = u.still || u.scene;
      v.dataset.closing = u.still ? "separate" : "";
      var mv = document.createElement("model-viewer");
      // Loaded now: model-viewer would wait until it is on screen, and the queue
      // waits for it.
      mv.setAttribute("loading", "eager");
      mv.setAttribute("camera-controls", "");
      mv.setAttribute("interaction-prompt", "none");
      mv.setAttribute("environment-image", "neutral");
      mv.setAttribute("exposure", "0.6");
      mv.setAttribute("shadow-intensity", "0");
      mv.setAttribute("alt", "grasp " + v.dataset.id);
      // Shown once the model is both read and drawn (model-viewer's load and
      // model-visibility events, in either order).
      var read = false, seen = false;
      function shown() { if (read && seen) v.dataset.state = "shown"; }
      mv.addEventListener("model-visibility", function (e) {
        if (e.detail && e.detail.visible) { seen = true; shown(); }
      });
      mv.addEventListener("load", function () {
        read = true;
        if (v.dataset.state !== "shown") v.dataset.state = "loaded";
        shown();
        var animated = mv.availableAnimations && mv.availableAnimations.length;
        v.querySelector(".play").hidden = !(animated || v.dataset.closing === "separate");
        if (animated && v.dataset.playWhenLoaded) { delete v.dataset.playWhenLoaded; play(mv); }
        settled(v);
      });
      mv.addEventListener("error", function () { v.dataset.state = "error"; settled(v); });
      mv.src = url;
      var stage = v.querySelector(".stage");
      stage.querySelector(".open").hidden = true;
      stage.appendChild(mv);
    });
  }
  function close(v) {
    var mv = v.querySelector("model-viewer");
    if (mv) mv.remove();
    var id = v.dataset.id;
    delete waiting[id];
    if (urls[id]) {
      URL.revokeObjectURL(urls[id].scene);
      if (urls[id].still) URL.revokeObjectURL(urls[id].still);
      delete urls[id];
    }
    var s = document.querySelector('script[data-view="' + id + '"]');
    if (s) s.remove();
    delete v.dataset.state;
    settled(v);
    v.querySelector(".play").hidden = true;
    v.querySelector(".open").hidden = false;
  }
  function play(mv) { mv.currentTime = 0; mv.play({ repetitions: 1 }); }
  var auto = document.getElementById("auto3d");
  var io = new IntersectionObserver(function (entries) {
    entries.forEach(function (e) {
      var state = e.target.dataset.state;
      if (e.isIntersecting) { if (auto.checked) open(e.target); }
      else if (state === "queued") delete e.target.dataset.state;
      else if (state) close(e.target);
    });
  }, { rootMargin: "400px 0px" });
  document.querySelectorAll("div.view").forEach(function (v) {
    io.observe(v);
    v.querySelector(".open").addEventListener("click", function () { open(v); });
    v.querySelector(".play").addEventListener("click", function () {
      var mv = v.querySelector("model-viewer");
      if (!mv) return;
      if (v.dataset.closing === "separate") {
        // The scene itself, skinned and animated, then played once it is shown.
        v.dataset.closing = "";
        v.dataset.playWhenLoaded = "1";
        mv.src = urls[v.dataset.id].scene;
      } else play(mv);
    });
  });
})();
