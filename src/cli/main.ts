#!/usr/bin/env node
/**
 * The `ccsubdiv` command: dispatch to commands/*.ts. Every failure is one line on stderr and a
 * non-zero exit: 1 for bad input (the message names file, line, face or vertex), 2 for bad
 * usage, 70 for an internal error (a bug: please report it). Never a stack trace.
 * `ccsubdiv COMMAND --help` (or -h, or `ccsubdiv help COMMAND`) prints that command's options.
 */
import { CcError } from '../mesh/errors.js';
import { UsageError, wantsHelp } from './args.js';
import { commandUsage, findCommand, usage } from './commands/help.js';
import { VERSION } from './io.js';

export async function main(argv: string[]): Promise<number> {
  const [name, ...rest] = argv;
  try {
    if (name === undefined || name === '--help' || name === '-h') {
      console.log(usage());
      return name === undefined ? 2 : 0;
    }
    if (name === '--version') {
      console.log(VERSION);
      return 0;
    }
    const command = findCommand(name);
    if (wantsHelp(rest)) {
      console.log(commandUsage(command));
      return 0;
    }
    await command.run(rest);
    return 0;
  } catch (e) {
    if (e instanceof UsageError) {
      const known = name !== undefined && !e.message.startsWith('unknown command');
      console.error(`ccsubdiv: ${e.message} (see 'ccsubdiv ${known ? `${name} --help` : 'help'}')`);
      return 2;
    }
    if (e instanceof CcError) {
      console.error(`ccsubdiv: ${e.message}`);
      return 1;
    }
    const msg = e instanceof Error ? e.message : String(e);
    console.error(`ccsubdiv: internal error: ${msg.split('\n')[0]} (this is a bug; please report it with the input)`);
    return 70;
  }
}

process.exitCode = await main(process.argv.slice(2));
