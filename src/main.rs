fn main() {
    println!("ndfscope");
}
