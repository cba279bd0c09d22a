// Starts `tsc lsp` for .tw worlds and PPDDL files and connects VS Code to it.
"use strict";
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const path = vscode.workspace.getConfiguration("tsc").get("path") || "tsc";
  const server = { command: path, args: ["lsp"], transport: TransportKind.stdio };
  client = new LanguageClient(
    "tsc",
    "tsc",
    { run: server, debug: server },
    {
      documentSelector: [
        { scheme: "file", language: "tw" },
        { scheme: "file", language: "ppddl" },
        { scheme: "untitled", language: "tw" },
        { scheme: "untitled", language: "ppddl" },
      ],
    }
  );
  client.start().catch((e) => {
    vscode.window.showErrorMessage(
      `tsc: could not start \`${path} lsp\` (${e.message}). Set "tsc.path" to the tsc binary.`
    );
  });
  context.subscriptions.push({ dispose: () => client && client.stop() });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
