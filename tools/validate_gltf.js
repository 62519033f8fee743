#!/usr/bin/env node
// Validates a .glb/.gltf file with the Khronos glTF-Validator (npm package gltf-validator
// 2.0.0-dev.3.10, installed into tools/node_modules by `tools/setup.sh --with-test-tools`). Prints
// "errors N warnings N infos N hints N" and each error; exits 0 when there are no errors,
// 1 when there are, 2 when the validator or the file cannot be loaded.
'use strict';
const fs = require('fs');
const path = require('path');

let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed (tools/setup.sh --with-test-tools installs it)');
  process.exit(2);
}
const file = process.argv[2];
if (!file) {
  console.error('usage: node tools/validate_gltf.js FILE.glb');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error(`${file}: ${e.message}`);
  process.exit(2);
}
const dir = path.dirname(file);
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 100,
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, data) => err ? reject(err.toString()) : resolve(new Uint8Array(data)));
  }),
}).then((report) => {
  const i = report.issues;
  console.log(`errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
  for (const m of i.messages) {
    if (m.severity <= 1) console.log(`${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
  }
  process.exit(i.numErrors === 0 ? 0 : 1);
}).catch((e) => {
  console.error(`${file}: validator failed: ${e}`);
  process.exit(2);
});
