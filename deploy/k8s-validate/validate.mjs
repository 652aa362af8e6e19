// Validates Kubernetes manifests offline against the API schemas shipped in kubernetes-models
// (core APIs) and @kubernetes-models/prometheus-operator (ServiceMonitor, PrometheusRule), and
// rejects unknown fields, which those schemas alone accept.
//
//   node validate.mjs DIR...   (every *.yaml directly in each DIR except kustomization.yaml)
//
// Unknown fields: the schemas do not forbid extra properties, so each field of an otherwise valid
// document is checked on its own: its value is replaced by one that no schema type accepts, and
// the field is known only when the schema then reports an error at exactly that field. A field
// the schema does not describe produces no error and is reported as unknown. Keys of free-form
// maps (labels, ConfigMap data) are values of a typed map, so they count as known.
// Exit status: 0 when every document is valid, 1 otherwise, 2 for bad usage.
import { readFileSync, readdirSync, existsSync } from "node:fs";
import path from "node:path";
import { parseAllDocuments } from "yaml";

const kModules = {
  "v1": "kubernetes-models/v1",
  "apps/v1": "kubernetes-models/apps/v1",
  "batch/v1": "kubernetes-models/batch/v1",
  "policy/v1": "kubernetes-models/policy/v1",
  "autoscaling/v2": "kubernetes-models/autoscaling/v2",
  "networking.k8s.io/v1": "kubernetes-models/networking.k8s.io/v1",
  "rbac.authorization.k8s.io/v1": "kubernetes-models/rbac.authorization.k8s.io/v1",
  "monitoring.coreos.com/v1": "@kubernetes-models/prometheus-operator/monitoring.coreos.com/v1",
};

async function modelClass(apiVersion, kind) {
  const spec = kModules[apiVersion];
  if (!spec) return { error: `unsupported apiVersion "${apiVersion}"` };
  const mod = await import(spec);
  const cls = mod[kind];
  if (typeof cls !== "function") return { error: `apiVersion ${apiVersion} has no kind "${kind}"` };
  return { cls };
}

// The ajv errors of validating `doc` as `cls` (empty when valid).
function schemaErrors(cls, doc) {
  try {
    new cls(doc).validate();
    return [];
  } catch (e) {
    if (Array.isArray(e.errors)) return e.errors;
    throw e;
  }
}

const pointer = (segments) => segments.map((s) => "/" + String(s).replace(/~/g, "~0").replace(/\//g, "~1")).join("");
const dotted = (segments) => segments.map((s) => (typeof s === "number" ? `[${s}]` : `.${s}`)).join("").slice(1);

function setAt(doc, segments, value) {
  let node = doc;
  for (const s of segments.slice(0, -1)) node = node[s];
  node[segments[segments.length - 1]] = value;
}

// Paths of fields the schema does not know, below `segments` of `doc`.
function unknownFields(cls, doc, node, segments, out) {
  if (Array.isArray(node)) {
    node.forEach((item, i) => unknownFields(cls, doc, item, [...segments, i], out));
    return;
  }
  if (node === null || typeof node !== "object") return;
  for (const key of Object.keys(node)) {
    const at = [...segments, key];
    // apiVersion and kind are fixed by the model class; checked when picking it.
    if (at.length === 1 && (key === "apiVersion" || key === "kind")) continue;
    const probe = JSON.parse(JSON.stringify(doc));
    setAt(probe, at, Symbol("no schema type accepts this"));
    const where = pointer(at);
    const known = schemaErrors(cls, probe).some((e) => e.instancePath === where);
    if (!known) {
      out.push(dotted(at));
      continue;
    }
    unknownFields(cls, doc, node[key], at, out);
  }
}

async function validateFile(file) {
  const problems = [];
  const docs = parseAllDocuments(readFileSync(file, "utf8"));
  let count = 0;
  for (const [index, parsed] of docs.entries()) {
    const where = `${path.basename(file)}#${index + 1}`;
    if (parsed.errors.length > 0) {
      problems.push(`${where}: YAML: ${parsed.errors.map((e) => e.message).join("; ")}`);
      continue;
    }
    const doc = parsed.toJSON();
    if (doc === null || doc === undefined) continue;
    ++count;
    const { cls, error } = await modelClass(doc.apiVersion, doc.kind);
    if (error) {
      problems.push(`${where}: ${error}`);
      continue;
    }
    const errors = schemaErrors(cls, doc);
    if (errors.length > 0) {
      for (const e of errors) problems.push(`${where} ${doc.kind}: ${e.instancePath || "/"} ${e.message}`);
      continue;
    }
    const unknown = [];
    unknownFields(cls, doc, doc, [], unknown);
    for (const u of unknown) problems.push(`${where} ${doc.kind}: unknown field ${u}`);
    if (unknown.length === 0) console.log(`ok      ${where} ${doc.apiVersion} ${doc.kind} ${doc.metadata?.name ?? ""}`);
  }
  if (count === 0) problems.push(`${path.basename(file)}: no Kubernetes document`);
  return problems;
}

// kustomization.yaml: every resource it lists must exist (kubernetes-models has no Kustomization).
function checkKustomization(dir) {
  const file = path.join(dir, "kustomization.yaml");
  if (!existsSync(file)) return [];
  const k = parseAllDocuments(readFileSync(file, "utf8"))[0].toJSON();
  return (k.resources || [])
    .filter((r) => !existsSync(path.join(dir, r)))
    .map((r) => `kustomization.yaml: resource ${r} does not exist`);
}

const dirs = process.argv.slice(2);
if (dirs.length === 0) {
  console.error("usage: node validate.mjs DIR...");
  process.exit(2);
}
let problems = [];
for (const dir of dirs) {
  const files = readdirSync(dir)
    .filter((f) => f.endsWith(".yaml") && f !== "kustomization.yaml")
    .sort();
  if (files.length === 0) problems.push(`${dir}: no *.yaml files`);
  for (const f of files) problems = problems.concat(await validateFile(path.join(dir, f)));
  problems = problems.concat(checkKustomization(dir));
}
for (const p of problems) console.log(`INVALID ${p}`);
console.log(problems.length === 0 ? "all manifests valid" : `${problems.length} problem(s)`);
process.exit(problems.length === 0 ? 0 : 1);
