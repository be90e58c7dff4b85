// Validates a glTF/glb with the Khronos validator and prints the issue counts as JSON.
// Usage: node gltf_validate.js NODE_TOOLS_DIR FILE
const fs = require('fs');
const path = require('path');
const validator = require(path.resolve(process.argv[2], 'node_modules', 'gltf-validator'));
const bytes = new Uint8Array(fs.readFileSync(process.argv[3]));
validator.validateBytes(bytes, {uri: path.basename(process.argv[3])})
    .then((report) => {
      const i = report.issues;
      console.log(JSON.stringify({
        errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, hints: i.numHints,
        messages: i.messages.slice(0, 10)
      }));
    })
    .catch((error) => {
      console.error(error);
      process.exit(1);
    });
