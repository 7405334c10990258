"""dhcsv - read a dhsolve --format csv stream (one header line, then numbers) for the plots."""
import sys

import numpy as np


def read_csv(f, prog, what="samples"):
    """(header, data): the column names and a 2-D array, one row a record; exits when empty"""
    header = f.readline().strip().split(",")
    data = np.loadtxt(f, delimiter=",", ndmin=2)
    if data.shape[0] == 0:
        sys.exit(f"{prog}: no {what} on the input")
    return header, data


def columns(header, data):
    """the csv as a dict: column name -> values"""
    return {name: data[:, i] for i, name in enumerate(header)}
