#!/usr/bin/env python3
"""Checks that every CSV in a bench results folder parses with its header's column count.

Usage: check_results.py DIR. Exits 1 naming the file, line and field count of the first bad
row of each file (a method name such as "B1 interpolation, theta clamped" written unquoted
shifts every column after it), 0 when all rows match.
"""
import csv
import pathlib
import sys


def check(path):
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    if not rows:
        return [f'{path}: empty']
    header = rows[0]
    problems = []
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            problems.append(f'{path}: line {number}: {len(row)} fields, the header has {len(header)}: {row[:4]}')
            break
    if len(rows) < 2:
        problems.append(f'{path}: no rows below the header')
    return problems


def main():
    folder = pathlib.Path(sys.argv[1])
    files = sorted(folder.glob('*.csv'))
    if not files:
        print(f'{folder}: no CSV files')
        return 1
    problems = [p for f in files for p in check(f)]
    for p in problems:
        print(p)
    print(f'{len(files)} files checked, {len(problems)} problems')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
