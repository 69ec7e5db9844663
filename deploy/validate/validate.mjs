#!/usr/bin/env node
// Validates Kubernetes manifests (multi-document YAML) against the Kubernetes API's JSON schemas
// as shipped by the npm package kubernetes-models (generated from the upstream OpenAPI spec;
// pinned in package-lock.json), then a few rules of this project's deployment.
//   node deploy/validate/validate.mjs deploy/kubernetes.yaml deploy/kubernetes-gpu.yaml
// Prints one line per object; exit 0 when every object of every file is valid, 1 otherwise.
import { readFileSync } from "node:fs";
import { parseAllDocuments } from "yaml";

const CPU_ONLY = new Set(["Deployment", "Service", "NetworkPolicy", "HorizontalPodAutoscaler"]);

async function modelFor(apiVersion, kind) {
  if (typeof apiVersion !== "string" || typeof kind !== "string" || !/^[A-Za-z]+$/.test(kind))
    throw new Error(`apiVersion/kind missing or malformed (${apiVersion} ${kind})`);
  const path = `kubernetes-models/${apiVersion}/${kind}`;
  try {
    return (await import(path))[kind];
  } catch {
    throw new Error(`unknown apiVersion/kind ${apiVersion} ${kind}`);
  }
}

// Rules of this deployment that the API schema cannot express.
function projectRules(objs) {
  const errors = [];
  const deps = objs.filter((o) => o.kind === "Deployment");
  for (const d of deps) {
    const name = d.metadata?.name;
    const sel = d.spec?.selector?.matchLabels ?? {};
    const labels = d.spec?.template?.metadata?.labels ?? {};
    for (const [k, v] of Object.entries(sel))
      if (labels[k] !== v) errors.push(`Deployment ${name}: selector ${k}=${v} does not match the pod labels`);
    for (const c of d.spec?.template?.spec?.containers ?? []) {
      const args = c.args ?? [];
      const at = (flag) => args[args.indexOf(flag) + 1];
      if (at("--probe-host") !== "0.0.0.0" || at("--probe-port") !== "9465")
        errors.push(`Deployment ${name}: container ${c.name} must run --probe-host 0.0.0.0 --probe-port 9465`);
      for (const p of ["readinessProbe", "livenessProbe"]) {
        const port = c[p]?.httpGet?.port;
        const named = (c.ports ?? []).find((x) => x.name === port || x.containerPort === port);
        if (!named || named.containerPort !== 9465)
          errors.push(`Deployment ${name}: ${p} must target the probe-only port 9465`);
      }
      if (!c.resources?.limits?.memory || !c.resources?.requests?.cpu)
        errors.push(`Deployment ${name}: container ${c.name} needs a CPU request and a memory limit`);
    }
  }
  for (const h of objs.filter((o) => o.kind === "HorizontalPodAutoscaler")) {
    const ref = h.spec?.scaleTargetRef ?? {};
    if (!deps.some((d) => d.metadata?.name === ref.name && ref.kind === "Deployment"))
      errors.push(`HorizontalPodAutoscaler ${h.metadata?.name}: scaleTargetRef names no Deployment here`);
    if (!(h.spec?.metrics ?? []).some((m) => m.resource?.name === "cpu"))
      errors.push(`HorizontalPodAutoscaler ${h.metadata?.name}: must scale on CPU`);
  }
  for (const k of CPU_ONLY)
    if (!objs.some((o) => o.kind === k)) errors.push(`no ${k} in the file`);
  return errors;
}

let failed = 0;
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: validate.mjs FILE.yaml...");
  process.exit(2);
}
for (const file of files) {
  const objs = [];
  let fileFailed = 0;
  let docs;
  try {
    docs = parseAllDocuments(readFileSync(file, "utf8"));
  } catch (e) {
    console.log(`FAIL ${file}: ${e.message}`);
    failed++;
    continue;
  }
  for (const doc of docs) {
    if (doc.errors.length) {
      console.log(`FAIL ${file}: YAML: ${doc.errors[0].message}`);
      fileFailed++;
      continue;
    }
    const obj = doc.toJS();
    if (obj === null || obj === undefined) continue;
    const label = `${file}: ${obj.kind ?? "?"} ${obj.metadata?.name ?? "?"}`;
    try {
      const Model = await modelFor(obj.apiVersion, obj.kind);
      new Model(obj).validate();
      objs.push(obj);
      console.log(`ok   ${label}`);
    } catch (e) {
      console.log(`FAIL ${label}: ${String(e.message).split("\n")[0]}`);
      fileFailed++;
    }
  }
  for (const err of projectRules(objs)) {
    console.log(`FAIL ${file}: ${err}`);
    fileFailed++;
  }
  failed += fileFailed;
}
process.exit(failed ? 1 : 0);
