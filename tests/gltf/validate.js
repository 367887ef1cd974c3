// Checks glTF files with the Khronos glTF validator (npm's gltf-validator): every file
// with no error and no warning. Usage: node validate.js MODULE_DIR FILE...
// Exits 0 when all pass, 1 when one does not, 77 (a skipped test) without the validator.
const fs = require('fs');
const path = require('path');
let validator;
try {
  validator = require(path.join(process.argv[2], 'gltf-validator'));
} catch (e) {
  console.log(`the Khronos glTF validator is not installed in ${process.argv[2]} ` +
              '(./run.sh test installs it with npm): skipped');
  process.exit(77);
}
(async () => {
  let failed = 0;
  for (const file of process.argv.slice(3)) {
    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)));
    const { numErrors, numWarnings, messages } = report.issues;
    console.log(`${path.basename(file)}: ${numErrors} errors, ${numWarnings} warnings`);
    for (const m of messages.filter((m) => m.severity <= 1).slice(0, 10))
      console.log(`  ${m.code} at ${m.pointer}: ${m.message}`);
    if (numErrors > 0 || numWarnings > 0) ++failed;
  }
  process.exit(failed ? 1 : 0);
})();
