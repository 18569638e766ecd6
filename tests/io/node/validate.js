#!/usr/bin/env node
// Validate glTF 2.0 / GLB files with the Khronos glTF validator (npm `gltf-validator`).
// Usage: node validate.js FILE [FILE ...]
// Prints one JSON array of reports (the validator's own report objects, in argument
// order) on stdout. External resources (.bin, images) are read relative to each file.
'use strict';
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');

async function validateOne(file) {
  const data = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(file);
  return validator.validateBytes(data, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, buf) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(buf)));
      }),
  });
}

(async () => {
  const reports = [];
  for (const f of process.argv.slice(2)) reports.push(await validateOne(f));
  process.stdout.write(JSON.stringify(reports));
})().catch((e) => {
  process.stderr.write(String(e && e.stack ? e.stack : e) + '\n');
  process.exit(1);
});
