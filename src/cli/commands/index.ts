/** The commands of `ccsubdiv` in the order `ccsubdiv help` lists them (help and version: help.ts). */
import type { Command } from '../args.js';
import { bench } from './bench.js';
import { demo } from './demo.js';
import { info } from './info.js';
import { limit } from './limit.js';
import { plan } from './plan.js';
import { refine } from './refine.js';
import { render } from './render.js';
import { tessellate } from './tessellate.js';

export const COMMANDS: Command[] = [refine, info, limit, tessellate, render, bench, plan, demo];
