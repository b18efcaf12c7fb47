// Runs the Khronos glTF-Validator (npm gltf-validator) on each .glb named on the command line
// and prints one JSON line per file: its name and the validator's issues summary and messages.
import { readFile } from "node:fs/promises";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");

for (const path of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(await readFile(path)), {
    maxIssues: 100,
    externalResourceFunction: () => Promise.reject(new Error("a .glb export names no external resources")),
  });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  console.log(JSON.stringify({ path, validatorVersion: report.validatorVersion, numErrors, numWarnings, numInfos, numHints,
                               messages, info: report.info }));
}
