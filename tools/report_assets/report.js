// laxray report: the rollout browser. Plain JavaScript, no libraries, no network: the data
// comes from data.js (window.LAXRAY_REPORT), written by `laxray report`. Every view and filter
// lives in the URL hash, so a link (or a headless browser) can open any filtered list.
"use strict";
(function () {
  const R = window.LAXRAY_REPORT;
  const main = document.getElementById("main");
  const nav = document.getElementById("nav");

  // a DOM element with attributes / properties and children (strings become text)
  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null || v === false) continue;
      if (k === "class") e.className = v;
      else if (k === "style") Object.assign(e.style, v);
      else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
      else if (k.startsWith("data-")) e.setAttribute(k, v);
      else e[k] = v;
    }
    for (const c of children.flat()) {
      if (c === undefined || c === null) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }

  if (!R || R.format !== "laxray.report/1") {
    main.replaceChildren(el("p", { class: "error" },
      "data.js is missing or not a laxray report (run laxray report RESULT.json --out DIR)."));
    return;
  }

  const pct = (x) => (100 * x).toFixed(0) + "%";
  const cm = (m) => (100 * m).toFixed(1);
  const policyNames = R.policies.map((p) => p.name);
  const display = {};
  for (const p of R.policies) display[p.name] = p.display;

  // scenes: one per (occluders, scene index), with each policy's rollout on it
  const scenes = new Map();
  for (const r of R.rollouts) {
    const key = r.occluders + "/" + r.scene;
    if (!scenes.has(key))
      scenes.set(key, { occluders: r.occluders, scene: r.scene, seed: r.scene_seed, by: {} });
    scenes.get(key).by[r.policy] = r;
  }
  const sceneList = [...scenes.values()].sort(
    (a, b) => a.occluders - b.occluders || a.scene - b.scene);

  // the hash <-> parameters; the filter keys are carried between the list and a scene
  const FILTERS = ["policy", "occluders", "outcome", "a", "b"];
  function params() {
    return new URLSearchParams(location.hash.replace(/^#/, ""));
  }
  function href(obj) {
    const p = new URLSearchParams();
    for (const [k, v] of Object.entries(obj)) if (v !== undefined && v !== null && v !== "") p.set(k, v);
    return "#" + p.toString();
  }
  function filtersOf(p) {
    const f = {};
    for (const k of FILTERS) f[k] = p.get(k) || "";
    return f;
  }

  // does a scene pass the filters? outcome refers to the chosen policy (any policy without
  // one); a: that policy succeeded, b: that policy failed
  function matches(s, f) {
    if (f.occluders && s.occluders !== Number(f.occluders)) return false;
    if (f.outcome) {
      const want = f.outcome === "success";
      const pols = f.policy ? [f.policy] : policyNames;
      if (!pols.some((q) => s.by[q] && s.by[q].success === want)) return false;
    }
    if (f.a && !(s.by[f.a] && s.by[f.a].success)) return false;
    if (f.b && !(s.by[f.b] && !s.by[f.b].success)) return false;
    return true;
  }

  function outcomeText(r) {
    if (!r) return "–";
    if (r.success) return "✓ " + r.steps;
    return "✗ " + r.steps + (r.termination === "no_action" ? " no push" : "");
  }

  function header() {
    const c = R.config;
    document.getElementById("source").textContent =
      R.source + " (laxray " + c.version + "): " + R.policies.length + " policies × " +
      R.occluders.length + " occluder counts × " + R.scenes + " scenes, ≤ " + c.max_actions +
      " actions, success = " + pct(c.reveal) + " visible, " + c.perception + " perception" +
      (c.noise ? ", with sensor noise" : "") + "; " + R.rollouts.length +
      " rollouts re-run from their seeds" + (R.complete ? "" : " (checkpoint: incomplete)");
  }

  function navigation(p) {
    const f = filtersOf(p);
    nav.replaceChildren(
      el("a", { href: "#view=cells" }, "Cells"),
      el("a", { href: href(Object.assign({ view: "scenes" }, f)) }, "Scenes"));
  }

  // Table I layout: occluder counts down, policies across; a cell links to its scenes
  function renderCells() {
    const head = el("tr", {}, el("th", {}, "Occl."), R.policies.map((p) => el("th", {}, p.display)));
    const rows = R.occluders.map((n) => el("tr", {}, el("th", {}, String(n)),
      policyNames.map((p) => {
        const c = R.cells.find((x) => x.policy === p && x.occluders === n);
        if (!c) return el("td", {}, "–");
        const ci = c.success_ci95;
        return el("td", { class: "num" }, el("a", {
          href: href({ view: "scenes", policy: p, occluders: n }),
          title: c.successes + "/" + c.n + " succeeded; steps over successes",
        }, pct(c.success_rate), " ", el("span", { class: "ci" },
          "[" + (100 * ci[0]).toFixed(0) + "," + (100 * ci[1]).toFixed(0) + "]"),
        el("br"), el("span", { class: "ci" },
          c.steps_mean === null ? "– steps" : c.steps_mean.toFixed(2) + " steps")));
      })));
    const avg = el("tr", {}, el("th", {}, "Avg"), policyNames.map((p) => {
      const a = R.average.find((x) => x.policy === p);
      return el("td", { class: "num" }, a ? pct(a.success_rate) : "–");
    }));
    main.replaceChildren(
      el("h2", {}, "Cells"),
      el("p", {}, "Success rate [Wilson 95 % interval] and mean steps over successful rollouts. ",
        "Click a cell for its scenes."),
      el("table", { class: "cells", id: "cells" }, el("thead", {}, head), el("tbody", {}, rows, avg)));
  }

  function select(name, label, options, value) {
    const s = el("select", { name: name, id: "filter-" + name, onchange: (e) => {
      const p = params();
      if (e.target.value) p.set(name, e.target.value); else p.delete(name);
      p.set("view", "scenes");
      location.hash = p.toString();
    } }, options.map(([v, t]) => el("option", { value: v, selected: v === value }, t)));
    return el("label", {}, label + " ", s);
  }

  // the scene list: each scene with every policy's outcome, filtered by the hash
  function renderScenes(p) {
    const f = filtersOf(p);
    const pol = [["", "any"]].concat(R.policies.map((q) => [q.name, q.display]));
    const form = el("div", { class: "filters" },
      select("policy", "policy", pol, f.policy),
      select("occluders", "occluders", [["", "any"]].concat(
        R.occluders.map((n) => [String(n), String(n)])), f.occluders),
      select("outcome", "outcome", [["", "any"], ["success", "success"], ["failure", "failure"]],
        f.outcome),
      select("a", "succeeded:", pol, f.a),
      select("b", "and failed:", pol, f.b));
    const shown = sceneList.filter((s) => matches(s, f));
    const head = el("tr", {}, el("th", {}, "occl."), el("th", {}, "scene"), el("th", {}, "seed"),
      R.policies.map((q) => el("th", { class: q.name === f.policy ? "highlight" : "" }, q.display)));
    const rows = shown.map((s) => el("tr", {
      class: "scene-row", "data-occluders": s.occluders, "data-scene": s.scene,
      onclick: () => { location.hash = href(Object.assign({ view: "scene", o: s.occluders, k: s.scene }, f)); },
    }, el("td", { class: "num" }, String(s.occluders)),
    el("td", { class: "num" }, el("a", {
      href: href(Object.assign({ view: "scene", o: s.occluders, k: s.scene }, f)),
    }, String(s.scene))),
    el("td", { class: "ci" }, s.seed),
    policyNames.map((q) => {
      const r = s.by[q];
      return el("td", {
        class: "outcome " + (r ? (r.success ? "ok" : "fail") : "") + (q === f.policy ? " highlight" : ""),
        title: r ? r.termination + ", final visible " + pct(r.final_visible_fraction) : "",
      }, outcomeText(r));
    })));
    main.replaceChildren(
      el("h2", {}, "Scenes"),
      form,
      el("p", { id: "scene-count" }, shown.length + " of " + sceneList.length + " scenes"),
      el("p", { class: "ci" }, "✓ n: revealed after n pushes; ✗ n: failed after n pushes. " +
        "Outcome refers to the chosen policy (any policy when none is chosen). Click a row for its rollouts."),
      el("table", { class: "scenes", id: "scenes" }, el("thead", {}, head), el("tbody", {}, rows)));
  }

  function caption(fr, t, r) {
    if (fr.kind === "push") {
      const moved = fr.object < 0 ? "no object behind the mask: nothing moved"
        : "moved " + cm(fr.actual_distance) + " cm, " + fr.objects_moved + " object(s)";
      return [el("b", {}, "step " + (t + 1)), ": push object " + fr.object + " (mask " + fr.label +
        "), " + fr.blade_side + " blade, " + cm(fr.requested_distance) + " cm; " + moved,
      el("br"), "visible " + pct(fr.visible) + " → " + pct(fr.visible_after),
      el("br"), "score " + fr.score.toPrecision(4) + ", c_t " + fr.entropy.toFixed(3) + ", " +
        fr.candidates + " candidates"];
    }
    if (fr.kind === "pick_place") {
      const where = fr.onto === 0 ? "the floor" : "mask " + fr.onto;
      const result = fr.outcome === "placed"
        ? "placed" + (fr.support < 0 ? " on the floor" : " on object " + fr.support)
        : fr.outcome + (fr.reason ? " (" + fr.reason + ")" : "") + ": nothing moved";
      return [el("b", {}, "step " + (t + 1)), ": pick object " + fr.object + " (mask " + fr.label +
        ") → " + where + ", by " + cm(fr.translation[0]) + ", " + cm(fr.translation[1]) +
        " cm; " + result,
      el("br"), "visible " + pct(fr.visible) + " → " + pct(fr.visible_after),
      el("br"), "score " + fr.score.toPrecision(4) + ", c_t " + fr.entropy.toFixed(3) + ", " +
        fr.candidates + " candidates"];
    }
    if (fr.kind === "no_action")
      return [el("b", {}, "no push left"), " (visible " + pct(fr.visible) + "): " + r.termination];
    return [el("b", {}, "final view"), ": visible " + pct(fr.visible) + ", " +
      (r.success ? "revealed" : "failed (" + r.termination + ")")];
  }

  // one filmstrip column of a rollout's image, scaled
  function frameImage(r, t, scale) {
    const F = R.frame;
    const n = r.frames.length;
    const total = n * F.width + (n - 1) * F.gap;
    return el("div", { class: "frame-img", style: {
      width: F.width * scale + "px", height: F.height * scale + "px",
      backgroundImage: "url(" + JSON.stringify(r.image) + ")",
      backgroundSize: total * scale + "px " + F.height * scale + "px",
      backgroundPosition: -t * (F.width + F.gap) * scale + "px 0px",
    } });
  }

  // a scene: the policies side by side, step by step (paper Fig. 6 per column)
  function renderScene(p) {
    const f = filtersOf(p);
    const key = p.get("o") + "/" + p.get("k");
    const s = scenes.get(key);
    if (!s) {
      main.replaceChildren(el("p", { class: "error" }, "No scene " + key + " in this report."));
      return;
    }
    const scale = Number(p.get("scale")) || 0.7;
    const shown = sceneList.filter((x) => matches(x, f));
    const at = shown.indexOf(s);
    const go = (x) => href(Object.assign({ view: "scene", o: x.occluders, k: x.scene }, f));
    const pager = el("p", {},
      el("a", { href: href(Object.assign({ view: "scenes" }, f)) }, "← scene list"), " · ",
      at > 0 ? el("a", { href: go(shown[at - 1]), id: "prev" }, "previous") : "previous", " · ",
      at >= 0 && at + 1 < shown.length ? el("a", { href: go(shown[at + 1]), id: "next" }, "next") : "next",
      at >= 0 ? " (" + (at + 1) + " of " + shown.length + " filtered scenes)" : "");
    const pols = policyNames.filter((q) => s.by[q]);
    const rows = Math.max(...pols.map((q) => s.by[q].frames.length));
    const head = el("tr", {}, pols.map((q) => {
      const r = s.by[q];
      return el("th", { "data-policy": q, style: { maxWidth: R.frame.width * scale + "px" } },
        display[q], " ",
        el("span", { class: r.success ? "ok" : "fail" }, outcomeText(r)),
        el("div", { class: "ci" }, "trace " + r.trace_hash));
    }));
    const body = [];
    for (let t = 0; t < rows; ++t)
      body.push(el("tr", {}, pols.map((q) => {
        const r = s.by[q];
        const fr = r.frames[t];
        if (!fr) return el("td", {});
        const kind = fr.kind === "push" || fr.kind === "pick_place" ? "step"
          : fr.kind === "no_action" ? "no-action" : "final";
        return el("td", {}, el("div", { class: "frame " + kind, "data-policy": q, "data-t": t },
          frameImage(r, t, scale),
          el("div", { class: "caption", style: { maxWidth: R.frame.width * scale + "px" } },
            caption(fr, t, r))));
      })));
    const sizes = [["0.5", "small"], ["0.7", "medium"], ["1", "full size"]];
    const size = el("label", {}, "images ", el("select", { id: "scale", onchange: (e) => {
      const q = params();
      q.set("scale", e.target.value);
      location.hash = q.toString();
    } }, sizes.map(([v, t]) => el("option", { value: v, selected: Number(v) === scale }, t))));
    const legend = el("p", { class: "legend" }, size, " ",
      el("span", {}, el("i", { class: "swatch", style: { background: "rgb(255,220,0)" } }), "P_t"),
      el("span", {}, el("i", { class: "swatch", style: { background: "rgb(60,140,255)" } }), "P'_{t-1}"),
      el("span", {}, el("i", { class: "swatch", style: { background: "#fff" } }), "P'_t"),
      el("span", {}, "green: blade and push arrow; under each colour image its depth image and the distributions"));
    main.replaceChildren(
      el("h2", {}, s.occluders + " occluders, scene " + s.scene),
      el("p", { class: "ci" }, "scene seed " + s.seed),
      pager, legend,
      el("table", { class: "rollouts", id: "rollouts" }, el("thead", {}, head), el("tbody", {}, body)));
  }

  function render() {
    const p = params();
    const view = p.get("view") || "cells";
    navigation(p);
    if (view === "scenes") renderScenes(p);
    else if (view === "scene") renderScene(p);
    else renderCells();
  }

  header();
  window.addEventListener("hashchange", render);
  render();
})();
