// What the page says when it cannot go on: a PageError's message is shown as it is (any
// other error as "unexpected error: ..."); the API's arguments are checked here too.

export class PageError extends Error {}

export function checkNumber(value, name, low, high) {
  if (!Number.isInteger(value) || value < low || value > high) throw new RangeError(`${name} must be a whole number in ${low} .. ${high}, not ${value}`);
  return value;
}
