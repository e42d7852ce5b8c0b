#!/usr/bin/env python3
"""Prints the table of src/vdbmarch/core/ExpNegTable.h: 2^(-j/64) for j = 0..63 as a
double (correctly rounded) and the double nearest to what the first leaves, both as
hexadecimal literals, computed in 80-digit decimal arithmetic (Python's decimal module,
independent of any libm)."""
from decimal import Decimal, getcontext

getcontext().prec = 80
for j in range(64):
    exact = Decimal(2) ** (Decimal(-j) / Decimal(64))
    hi = float(str(exact))
    lo = float(str(exact - Decimal(hi)))
    print(f"    {{{hi.hex()}, {lo.hex()}}},")
