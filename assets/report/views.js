(function () {
  // Scene scripts call graspforgeScene(id, base64) once loaded: the bytes become a
  // blob URL that the view's <model-viewer> reads (a page opened from disk may not
  // fetch the .glb itself).
  var urls = {}, waiting = {};
  window.graspforgeScene = function (id, b64) {
    var s = atob(b64), a = new Uint8Array(s.length);
    for (var i = 0; i < s.length; i++) a[i] = s.charCodeAt(i);
    urls[id] = URL.createObjectURL(new Blob([a], { type: "model/gltf-binary" }));
    var w = waiting[id] || [];
    delete waiting[id];
    w.forEach(function (f) { f(urls[id]); });
  };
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
    scene(v, function (url) {
      if (v.dataset.state !== "loading") return settled(v);
      var mv = document.createElement("model-viewer");
      mv.setAttribute("camera-controls", "");
      mv.setAttribute("interaction-prompt", "none");
      mv.setAttribute("environment-image", "neutral");
      mv.setAttribute("exposure", "0.6");
      mv.setAttribute("shadow-intensity", "0.6");
      mv.setAttribute("alt", "grasp " + v.dataset.id);
      mv.addEventListener("load", function () {
        v.dataset.state = "shown";
        v.querySelector(".play").hidden = !(mv.availableAnimations && mv.availableAnimations.length);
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
    if (urls[id]) { URL.revokeObjectURL(urls[id]); delete urls[id]; }
    var s = document.querySelector('script[data-view="' + id + '"]');
    if (s) s.remove();
    delete v.dataset.state;
    settled(v);
    v.querySelector(".play").hidden = true;
    v.querySelector(".open").hidden = false;
  }
  var auto = document.getElementById("auto3d");
  var io = new IntersectionObserver(function (entries) {
    entries.forEach(function (e) {
      if (e.isIntersecting) { if (auto.checked) open(e.target); }
      else if (e.target.dataset.state === "shown") close(e.target);
      else if (e.target.dataset.state === "queued") delete e.target.dataset.state;
    });
  }, { rootMargin: "400px 0px" });
  document.querySelectorAll("div.view").forEach(function (v) {
    io.observe(v);
    v.querySelector(".open").addEventListener("click", function () { open(v); });
    v.querySelector(".play").addEventListener("click", function () {
      var mv = v.querySelector("model-viewer");
      if (mv) { mv.currentTime = 0; mv.play({ repetitions: 1 }); }
    });
  });
})();
