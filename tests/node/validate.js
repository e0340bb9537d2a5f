// Runs the Khronos glTF validator (the pinned npm package beside this file) on one GLB and
// prints its report as JSON on stdout: `node tests/node/validate.js FILE.glb`.
"use strict";
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

const file = process.argv[2];
if (!file) {
  console.error("usage: node validate.js FILE.glb");
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
// maxIssues 0: every issue reported, none cut off.
validator.validateBytes(bytes, {uri: path.basename(file), maxIssues: 0})
  .then((report) => { process.stdout.write(JSON.stringify(report) + "\n"); })
  .catch((error) => { console.error(String(error)); process.exit(1); });
